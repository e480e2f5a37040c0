"""MJCF assets of the environments (and the generator of ``puma560.xml``)."""
