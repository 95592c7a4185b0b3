"""The firmware as the host sees it: in-process (ctypes, ``sil``) or as a
process on a CAN interface (``can``), behind one link interface, plus the
frame codec of the hot path (``frames``)."""
