"""The numerical wave flume: the case (`case`), the record of its gauges (`record`), their observers
(`observers`), the objectives F_S / F_T and the other metrics (`metrics`, where they are defined) and the
figures (`plots`)."""

from .case import FlumeCase, Windows
from .metrics import PAPER_CONVENTION
from .record import FlumeRecord

__all__ = ["PAPER_CONVENTION", "FlumeCase", "FlumeRecord", "Windows"]
