# yaml-language-server: $schema=../schemas/network.schema.json
# combined_bodies_sequential.yaml whose members grow into their surface only from patches
# of at least 20 records (grow_marks' min_seed).  A few records of another body can
# satisfy (4.6) for a found body by chance; grown over continuous depth by 8 px (the
# surface) and 3 more (the segment), they claimed that body's surface before it was
# searched.  Two bodies, seed 0 of the count sweep, with the scene's exact flow: 4 such
# records of the far sphere claimed 245 of its 497, and it was never found; with
# min_seed 20 both spheres are found (docs/combined.md, "What the misses are").
extends: combined_bodies_sequential.yaml
name: combined_bodies_seeded
description: combined_bodies_sequential whose members claim their surface only from patches of at least 20 records.
populations:
  surface_<b>:
    foreach: {b: [1, 2, 3, 4]}
    kind: retinotopic
    doc: "Body <b>'s members grown up to reach px over continuous depth from their patches of at least min_seed records: the gate's marks."
    fields: [output]
    unit: {function: grow_marks, reach: 8, tolerance: 0.1, min_seed: 20}
    sites: {marks: {function: sum}, depth: {function: sum}}
  segment_<b>:
    foreach: {b: [1, 2, 3, 4]}
    kind: retinotopic
    doc: "Body <b>'s segment: its marks grown up to reach px over continuous depth from their patches of at least min_seed records."
    fields: [output]
    unit: {function: grow_marks, reach: 3, tolerance: 0.1, min_seed: 20}
    sites: {marks: {function: sum}, depth: {function: sum}}
