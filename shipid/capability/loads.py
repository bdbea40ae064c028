"""The environment of a capability study (moved to :mod:`shipid.environment.assemble`, shared with the
DP simulator and the mooring study; kept here so existing imports keep working)."""
from shipid.environment.assemble import Environment, build_environment

__all__ = ["Environment", "build_environment"]
