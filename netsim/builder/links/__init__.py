"""Link families: how outputs of one population reach a site of another.

Importing this package registers the built-in kinds (``stencil``, ``one_to_one``,
``weights``, ``mask``, ``constraint``, ``readout``, ``rigid_estimate``);
:mod:`netsim.registry` documents how to add one.
"""

from netsim.builder.links.base import FIELDS_PARAM, IncomingLink, LinkFamily
from netsim.builder.links.constraint import ConstraintLinks
from netsim.builder.links.estimate import RigidEstimateLinks
from netsim.builder.links.mask import MaskLinks
from netsim.builder.links.one_to_one import OneToOneLinks
from netsim.builder.links.readout import ReadoutLinks
from netsim.builder.links.stencil import StencilLinks
from netsim.builder.links.weights import WeightLinks

__all__ = ["FIELDS_PARAM", "ConstraintLinks", "IncomingLink", "LinkFamily", "MaskLinks",
           "OneToOneLinks", "ReadoutLinks", "RigidEstimateLinks", "StencilLinks", "WeightLinks"]
