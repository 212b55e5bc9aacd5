"""Deployment: ONNX export with explicit LSTM state, the onnxruntime navigator, the observation
assembler a robot-side node fills, and the latency benchmark."""

from resnav.deploy.assembler import ElevationGrid, ObservationAssembler, RobotInputs
from resnav.deploy.layout import PolicyMetadata, Rates, TermSpec
from resnav.deploy.runtime import OnnxNavigator, OnnxPolicy

__all__ = [
    "ElevationGrid",
    "ObservationAssembler",
    "OnnxNavigator",
    "OnnxPolicy",
    "PolicyMetadata",
    "Rates",
    "RobotInputs",
    "TermSpec",
]
