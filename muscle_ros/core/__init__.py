"""The model core: pure numpy, no ROS. Curves, models, activation dynamics and the integrator."""
from .bank import BankOutputs, MuscleBank
from .params import ParameterError, validate_muscle

__all__ = ["BankOutputs", "MuscleBank", "ParameterError", "validate_muscle"]
