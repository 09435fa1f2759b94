"""Model dynamics from components (ocp/dynamics/component.py): the skeleton, actuators, passive
elements, contact, loop closures, muscles and joint reactions, assembled in
:mod:`ocp.dynamics.assembly`."""
from .assembly import COMPONENT_TYPES, Dynamics, MusculoskeletalDynamics, register_component
from .component import Base, Component, Declaration, Equations, PointConstraint, System, Variable

__all__ = ["COMPONENT_TYPES", "Base", "Component", "Declaration", "Dynamics", "Equations", "MusculoskeletalDynamics",
           "PointConstraint", "System", "Variable", "register_component"]
