# yaml-language-server: $schema=../schemas/network.schema.json
# networks/foe_hs.yaml with a mask on the line votes: a flow vector slower than
# `threshold` px/frame casts no vote into (r, theta).  Horn-Schunck fills textureless and
# slow regions (near the focus of expansion, where the flow is small) with vectors whose
# direction is mostly the smoothing's, not the scene's; the mask keeps them out of the
# Hough levels.  The speed is network state (a `norm` unit per pixel, one step behind the
# flow) and the mask acts one step after that, so the votes of step t come from the
# vectors whose speed at step t - 2 was above the threshold (the flow has settled long
# before the last Hough steps).  Everything else is the base network.
extends: foe_hs.yaml
name: foe_hs_masked
description: Horn-Schunck flow -> (r, theta) -> (foe_x, foe_y); slow vectors do not vote.
populations:
  speed:
    kind: retinotopic
    doc: "Speed |(u, v)| of each flow vector in px/frame: the marks of the mask slow_out."
    fields: [output]
    unit: {function: norm}
    sites: {input: {function: sum}}
links:
  speed_in: {kind: one_to_one, from: flow, fields: [u, v], to: speed.input}
  slow_out:
    kind: mask
    from: speed
    to: line_votes          # a constraint family: one enabled bit per flow vector
    rule: source            # enabled iff marked, i.e. speed >= threshold
    threshold: 0.25         # px/frame, about the slowest quarter of the motorcycle's vectors;
                            # a choice the paper leaves open (its flow is exact)
