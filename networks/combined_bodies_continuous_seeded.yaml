# yaml-language-server: $schema=../schemas/network.schema.json
# combined_bodies_continuous.yaml whose members claim their surface only from patches of
# at least 20 records (grow_marks' min_seed, as combined_bodies_seeded.yaml does for
# combined_bodies_sequential.yaml): a few records of another body that satisfy (4.6) by
# chance are not grown over that body's continuous depth.  On 9 scenes the continuous
# network miscounts (two bodies, seeds 0, 11, 14; three bodies, seeds 0, 5, 14, 15, 16,
# 18) it counted 3 right (two-body 11 and 14, three-body 5) and gave three-body seed 14 a
# phantom.  On the count sweep's 60 scenes (combined_count_continuous_seeded) it counts
# 20, 18 and 14 of 20 right, with 0, 1 and 2 phantoms (docs/combined.md, "Depth
# continuity along the flow").
extends: combined_bodies_continuous.yaml
name: combined_bodies_continuous_seeded
description: combined_bodies_continuous whose members claim their surface only from patches of at least 20 records.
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
