"""What every benchmark shares: machine information, report writing and CLI helpers.

* :mod:`~benchmarks.common.machine`: :func:`machine_info`, the machine a run measured.
* :mod:`~benchmarks.common.report`: :func:`write_report`, the JSON report and its companions
  (Markdown, CSV, plot) written beside it.
* :mod:`~benchmarks.common.cli`: the ``skillkg bench`` conventions (errors exit with code 2,
  comma-separated name lists).
* :mod:`~benchmarks.common.backends`: where episodes run (the local process pool or Ray),
  results in the items' order whatever ran them.
* :mod:`~benchmarks.common.runs`: where a run writes (a run directory under ``runs/`` unless
  ``--out`` is given; never the committed ``results/`` unless asked).
"""
