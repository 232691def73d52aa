"""Spec layer: YAML to validated, immutable spec objects; nothing numeric happens here.

:mod:`~netsim.spec.yamlio` parses YAML keeping the line of every key,
:mod:`~netsim.spec.expand` writes repeated structure once (``foreach``, ``extends``),
:mod:`~netsim.spec.schema` is the one description of every key, :mod:`~netsim.spec.network`
and :mod:`~netsim.spec.config` check networks and configs, and
:mod:`~netsim.spec.jsonschema` turns the schema into JSON Schema for editors.
"""
