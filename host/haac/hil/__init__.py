"""Hardware-in-the-loop: the firmware as a Linux process on a SocketCAN
interface (``haac-drive``, haac.hil.firmware) and the CANopen master; the plant
reaches it through haac.link.can.CanLink, the whole bus logged in candump format."""
