"""eval: the PyBullet sim-to-sim benchmark (harness, controllers, experiments, report).

Layout:

* :mod:`eval.sim` -- the PyBullet harness (1 kHz PD loop, 50 Hz controllers,
  state extraction, impulses, fall detection, energy records);
* :mod:`eval.controllers` -- the :class:`~eval.controllers.base.Controller`
  protocol and the stand / policy / QP controllers;
* :mod:`eval.experiments` -- the trial types and their analyses;
* :mod:`eval.stats` -- Wilson intervals, logistic fits, RMSE, DTW, SPARC, ...;
* :mod:`eval.energy` -- the cost of transport (paper Eq. 3-5);
* :mod:`eval.report` -- plots and the self-contained ``index.html``; ``python -m eval.report
  RESULTS_JSON`` rebuilds the reports from a results.json;
* :mod:`eval.results_md` -- ``results.md``: the paper's results next to ours and whether
  the paper's orderings of the gaits hold;
* :mod:`eval.benchmark` -- the command line (``python -m eval.benchmark``).
"""


class EvalError(Exception):
    """Bad input to the benchmark (unknown controller, bad policy dir, mismatch ...).

    The message is always a single line; the CLI prints it and exits with 2.
    """

    def __init__(self, message: str):
        super().__init__(" ".join(str(message).split()))
