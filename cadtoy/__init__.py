"""cadtoy: motion-guided mechanical toy modeling (Zhu et al., ACM TOG 2012).

The math (``spec``, ``analysis``, ``mechanisms``, ``kinematics``, ``synthesis``) is numpy/scipy
and never imports a CAD kernel; ``cadtoy.cad`` and ``part_templates`` do, lazily.
"""

__version__ = "0.1.0"
