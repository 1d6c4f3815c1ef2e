"""The reproduction report: every thesis claim of the registry beside armctl's number.

:func:`reproduce` runs the scenarios that the claims files name (``claims/*.toml``,
:func:`load_claims`), judges each claim on its run's ``metrics.json`` record and writes
one self-contained HTML page (``armctl reproduce``); :func:`render_topic` and
:func:`update_blocks` make the generated tables of ``docs/reproduction.md``.  Nothing
here computes: the numbers are the runs' records, the thesis numbers are the files'.
"""

from ._claims import OPS as OPS
from ._claims import Cause as Cause
from ._claims import CauseCheck as CauseCheck
from ._claims import Check as Check
from ._claims import Claim as Claim
from ._claims import Topic as Topic
from ._claims import claims_dir as claims_dir
from ._claims import load_claims as load_claims
from ._claims import read_topic as read_topic
from ._figures import FigureEntry as FigureEntry
from ._figures import load_figures as load_figures
from ._html import render_html as render_html
from ._html import verdict_id as verdict_id
from ._html import write_html as write_html
from ._judge import AGREEING as AGREEING
from ._judge import VERDICTS as VERDICTS
from ._judge import CauseOutcome as CauseOutcome
from ._judge import Outcome as Outcome
from ._judge import judge as judge
from ._judge import lookup as lookup
from ._judge import value_text as value_text
from ._markdown import blocks as blocks
from ._markdown import render_topic as render_topic
from ._markdown import update_blocks as update_blocks
from ._report import Report as Report
from ._reproduce import NOT_IN_ONLY as NOT_IN_ONLY
from ._reproduce import NOT_IN_QUICK as NOT_IN_QUICK
from ._reproduce import QUICK_SKIP as QUICK_SKIP
from ._reproduce import QUICK_SKIP_KINDS as QUICK_SKIP_KINDS
from ._reproduce import reproduce as reproduce
from ._reproduce import select as select
from ._runs import RunRecord as RunRecord
from ._runs import SourceRecorder as SourceRecorder
from ._runs import reusable as reusable
from ._runs import run_key as run_key
