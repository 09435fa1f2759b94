"""Parameter studies: sweeps and multi-starts of one problem, warm-started along continuation
chains, with exact sensitivities of the optimum (``kind: study`` files, ``sinew sweep``)."""
