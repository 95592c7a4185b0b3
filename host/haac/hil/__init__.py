"""Hardware-in-the-loop: the firmware as a Linux process on a SocketCAN
interface (``haac-drive``), the plant talking to it with python-can, the whole
bus logged in candump format."""
