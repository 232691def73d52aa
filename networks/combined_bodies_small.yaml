# yaml-language-server: $schema=../schemas/network.schema.json
# combined_bodies_signed.yaml whose confidence thresholds admit the smallest bodies of the
# count scenes (docs/combined.md, "The confidence threshold and the smallest bodies"):
#   members_<b>   min_fraction 0.012 (was 0.02): body <b> is found when at least 1.2 % of
#   gate_<b>      min_found 0.012            all records (197 at 128 x 128) are members.
#              The count scenes put every body on at least 3 % of the image (492 px at
#              128 x 128), and a small far body's members are 55-75 % of its pixels
#              (Horn-Schunck's flow is poorest near its outline).  At 2 % (328 records)
#              such a body sits on the threshold: three bodies, seed 16 of the count
#              sweep, the 518 px sphere had 338-414 members and was found on most steps
#              150-300, but not at step 300; seed 18, the 511 px box, never reached it.
#              At 1.2 % the signed network's four three-body misses (497, 1,231, 518 and
#              511 px) are found (297, 1,033, 361 and 314 members).
extends: combined_bodies_signed.yaml
name: combined_bodies_small
description: combined_bodies_signed whose bodies are found at 1.2 % of the records (not 2 %), so a body on 3 % of the image, the count scenes' smallest, is not on the threshold.
populations:
  members_<b>:
    foreach: {b: [1, 2, 3, 4]}
    kind: retinotopic
    doc: Recursive filtering, 1 (output) for the unclaimed records of body <b> that satisfy (4.6), or satisfied it at the last step and are within keep; claimed adds the earlier bodies'; found at 1.2 % of the records.
    fields: [potential, output, claimed, found]
    unit: {function: consistency, tolerance: 0.25, min_fraction: 0.012, keep: 0.5}
    sites: {records: {function: sum}, motion: {function: sum}, exclude: {function: sum}}
  gate_<b>:
    foreach: {b: [1, 2, 3, 4]}
    kind: retinotopic
    doc: "Body <b>'s masks: output, who votes (frozen once held; before body <b> is found, none while body <b> - 1 is not found); marks, its members' surface (0 when not found); closed = 1 - output; found, the confidence threshold (1.2 % of the records); held, 1 while closed on its marks."
    fields: [output, marks, closed, found, held]
    unit: {function: body_gate, prior_threshold: 0.005, min_marks: 0.2, min_found: 0.012, hold: true, freeze: true, enabled: true}
    sites: {marks: {function: sum}, prior: {function: product}, exclude: {function: sum}}
