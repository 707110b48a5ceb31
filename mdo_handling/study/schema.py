"""The study-file schema; lives in :mod:`mdo_handling.schema` (a bottom module).

Kept under this name so that ``from mdo_handling.study import schema`` goes on working; it
is the same module object, not a copy.
"""

import sys

from mdo_handling import schema as _schema

sys.modules[__name__] = _schema
