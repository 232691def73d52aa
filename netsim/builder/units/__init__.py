"""Built-in unit functions; importing this package registers them.

Add your own with :func:`netsim.registry.unit_function` (see its example) and name it in
a network file as ``unit: {function: my_name, ...params}``.
"""

from netsim.builder.units import (  # noqa: F401
    accumulator,
    basic,
    consistency,
    horn_schunck,
    marks,
    rigid,
    sampling,
    warping,
)
