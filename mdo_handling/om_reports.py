"""Whether the Problems this package builds let OpenMDAO write its automatic reports.

Off by default (a run folder holds our reports, and tests stay fast); ``mdo-handling
--reports VERB ...`` turns them on (:func:`enable`) for every Problem built afterwards:
the N2, driver scaling and the other reports OpenMDAO registers, in its usual
``<problem name>_out/reports`` folders.
"""

from __future__ import annotations

import os

ENV = "MDO_HANDLING_OPENMDAO_REPORTS"
"""Set to ``1`` by :func:`enable` (and so inherited by any process a run starts)."""


def enable() -> None:
    """Turn OpenMDAO's reports on for every Problem built from now on."""
    os.environ[ENV] = "1"
    os.environ.pop("OPENMDAO_REPORTS", None)


def problem_reports() -> bool:
    """The ``reports=`` argument of every ``om.Problem`` this package builds."""
    return os.environ.get(ENV) == "1"
