"""Builder layer: a validated network spec becomes arrays, allocated once.

:func:`netsim.builder.builder.build` turns a :class:`~netsim.spec.network.NetworkSpec` into a
:class:`~netsim.builder.builder.Model`: double-buffered populations
(:mod:`~netsim.builder.population`), link families that declare what they read and write
(:mod:`netsim.builder.links`) and the unit functions (:mod:`netsim.builder.units`).  Nengo
calls the same layer its builder.
"""
