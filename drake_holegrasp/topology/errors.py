"""The package's input errors, as the topology layer raises them (see drake_holegrasp.errors)."""

from ..errors import (
    ComplexParameterError,
    HolegraspError,
    InputFileError,
    PointCloudError,
    SettingError,
    check_setting,
)

__all__ = ["ComplexParameterError", "HolegraspError", "InputFileError", "PointCloudError",
           "SettingError", "check_setting"]
