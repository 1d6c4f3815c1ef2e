"""The ``armctl`` command line: a thin layer over the library."""
