"""Arm files: a TOML description of a plant, its design, controller, filter, simulation and
analysis, validated into frozen dataclasses (``smithpred init|design|simulate|analyze``)."""

from .build import ArmSetup, build, build_arm
from .document import arm_toml, parse_document
from .example import EXAMPLE_TOML
from .parse import load_config, parse_config
from .reader import ConfigError, Issue
from .schema import (
    AnalysisSpec,
    ArmConfig,
    ControllerSpec,
    DesignSpec,
    FilterSpec,
    FlexibleSpec,
    ModeSpec,
    PlantSpec,
    RunSpec,
    SignalSpec,
    SimulationSpec,
    SinusoidSpec,
    UncertaintySpec,
)

__all__ = [
    "EXAMPLE_TOML",
    "AnalysisSpec",
    "ArmConfig",
    "ArmSetup",
    "ConfigError",
    "ControllerSpec",
    "DesignSpec",
    "FilterSpec",
    "FlexibleSpec",
    "Issue",
    "ModeSpec",
    "PlantSpec",
    "RunSpec",
    "SignalSpec",
    "SimulationSpec",
    "SinusoidSpec",
    "UncertaintySpec",
    "arm_toml",
    "build",
    "build_arm",
    "load_config",
    "parse_config",
    "parse_document",
]
