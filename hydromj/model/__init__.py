"""What a machine is, read from its MJCF: the files a scene is made of and their digest, the
compile with room for the hydraulic blocks, the ``<custom>`` vocabulary, the scenes shipped.

Below ``sim/``, ``environments/`` and ``design/``: nothing here runs a simulation."""
