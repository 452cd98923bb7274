"""The kernel: the facts the orchestrator and the analysis share, each with one owner.

The orchestrator writes run directories and the analysis reads them; neither imports
the other, and both import this package (pure Python and numpy, no Evolver, no
plotting):

* :mod:`.runformat`: the run and sweep directories' format: file names, every CSV column
  (name, unit, meaning), the ``summary.json`` keys, the format version;
* :mod:`.outcome`: how a run ended (``summary.json`` key ``ending``), and which endings
  are a success;
* :mod:`.catenoid`: the critical catenoid's constants (``x_c``, ``d_c``, ``a_c``, its area);
* :mod:`.friction`: the friction laws ``f/gamma = F(Ca)`` (one power, a sum, a table),
  their speed in ``v0`` and ``v0 = (gamma/eta)(2/A)^(1/n)``;

(``tests/test_layering.py`` holds the orchestrator to importing nothing else of
``analysis``.)
"""
