"""A bridge to ``sympy.physics.control`` and python-control: systems in, block diagrams, loops out.

- :mod:`.systems`: transfer functions and state spaces read exactly (or refused, naming the
  value) and realised as plants with named outputs.
- :mod:`.blocks`: series, parallel, feedback with a dynamic ``H``, references, PID with a
  derivative filter and compensators given as transfer functions, each a plant or a law.
- :mod:`.export`: transfer functions and DC gains of any channel, SymPy state spaces, and
  python-control systems with numbers put in.

The bridge sits above the model: the model does not know it. The conversions are also offered as
methods of the model's classes (``Plant.from_transfer_function``, ``loop.transfer_function``,
``loop.to_control``), which this package adds to them when it is imported, as ``import
controlproofs`` does for any name it hands out.

python-control is optional (``pip install 'controlproofs[control]'``); only :func:`to_control`
and reading its systems need it.
"""

from ..closing import close_loop  # noqa: F401
from ..model import ClosedLoop, Plant  # noqa: F401  (handed out with their methods)
from .blocks import compensator, feedback, parallel, pid, series
from .export import dc_gain, inputs_of, linear_parts, outputs_of, state_space, to_control, transfer_function
from .systems import plant_from_state_space, plant_from_transfer_function


def _method(function, doc: str):
    def method(self, *args, **kwargs):
        return function(self, *args, **kwargs)

    method.__doc__ = doc
    method.__name__ = function.__name__
    return method


def _constructor(function, doc: str):
    def construct(cls, *args, **kwargs):
        return function(*args, **kwargs)

    construct.__doc__ = doc
    construct.__name__ = function.__name__
    return classmethod(construct)


Plant.from_transfer_function = _constructor(
    plant_from_transfer_function, "The plant ``Y = G (U + D)`` of a transfer function; see "
    ":func:`controlproofs.bridge.plant_from_transfer_function`.")
Plant.from_state_space = _constructor(
    plant_from_state_space, "The plant ``x' = A x + B u + E d``, ``y = C x + D u + F d``; see "
    ":func:`controlproofs.bridge.plant_from_state_space`.")
for _cls in (Plant, ClosedLoop):
    _cls.transfer_function = _method(transfer_function, "The transfer function of a channel (``output``, ``input``); "
                                     "see :func:`controlproofs.bridge.transfer_function`.")
    _cls.dc_gain = _method(dc_gain, "The gain of a channel at s = 0; see :func:`controlproofs.bridge.dc_gain`.")
    _cls.state_space = _method(state_space, "The SymPy StateSpace; see :func:`controlproofs.bridge.state_space`.")
    _cls.to_control = _method(to_control, "A python-control system at ``params``; see "
                              ":func:`controlproofs.bridge.to_control`.")

__all__ = ["ClosedLoop", "Plant", "close_loop", "compensator", "dc_gain", "feedback", "inputs_of", "linear_parts", "outputs_of", "parallel", "pid",
           "plant_from_state_space", "plant_from_transfer_function", "series", "state_space", "to_control",
           "transfer_function"]
