"""The MCAP log layer: ROS 2 CDR messages, provenance metadata, columnar reading."""

from teleoplog.log.columnar import Columns
from teleoplog.log.reader import DamagedLogWarning, LogReader, TopicInfo, TruncatedLogWarning
from teleoplog.log.writer import LogWriter

__all__ = ["Columns", "DamagedLogWarning", "LogReader", "LogWriter", "TopicInfo",
           "TruncatedLogWarning"]
