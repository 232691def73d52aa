# yaml-language-server: $schema=../schemas/network.schema.json
# combined_bodies_continuous.yaml whose members claim a surface only where they are a
# share of it (docs/combined.md, "A surface claimed by its share of members"):
#   surface_<b>, segment_<b>   min_share 0.2: the marks grow only within depth regions of
#              which at least 20 % of the units are marked.  A few records that satisfy
#              (4.6) by chance on another body's surface seeded growth over it before that
#              body was searched: two bodies, seed 0 of the count sweep, 4 stray members
#              on the far sphere's 497 px claimed 202 of them; seed 11, 13 on a 902 px
#              ellipsoid claimed 450; three bodies, seed 0, 9 and 42 claimed 297 and 451
#              (shares of 0.8-9 %).  A found body's members are 60-90 % of its region.
#              min_seed (a patch's size) could not tell a clump of 39 strays from a body's
#              first members; a share can
extends: combined_bodies_continuous.yaml
name: combined_bodies_shared
description: combined_bodies_continuous whose members grow over a depth region only where they are at least 20 % of it.
populations:
  surface_<b>:
    foreach: {b: [1, 2, 3, 4]}
    kind: retinotopic
    doc: "Body <b>'s members grown up to reach px over continuous depth, within the depth regions they are min_share of: the gate's marks."
    fields: [output]
    unit: {function: grow_marks, reach: 8, tolerance: 0.1, min_share: 0.2}
    sites: {marks: {function: sum}, depth: {function: sum}}
  segment_<b>:
    foreach: {b: [1, 2, 3, 4]}
    kind: retinotopic
    doc: "Body <b>'s segment: its marks grown up to reach px over continuous depth, within the depth regions they are min_share of."
    fields: [output]
    unit: {function: grow_marks, reach: 3, tolerance: 0.1, min_share: 0.2}
    sites: {marks: {function: sum}, depth: {function: sum}}
