# What netsim must say for each hostile or careless input of issue 13 (the first corpus is
# tests/broken/; this one has the same rules and its own test, tests/cli/test_broken_more.py).
#
# Every case: exit code 2, exactly one line on stderr, no traceback, in under 2 s, and no
# file or folder written anywhere (the run folder, runs/, or where a path would escape to).
# The line must hold `FILE:LINE: KEY: ` (the parts given here; `file` defaults to the case's
# own file, `file: null` means no file applies) and every string of `contains`; `suggest`
# asks for "(did you mean 'SUGGEST'?)".
#
# commands: validate and/or run (default both; a network file runs through a one-line
#   config naming it).  argv: an explicit command line; its words are replaced:
#   OUT a fresh run folder, FILE an existing plain file, DANGLING a dangling symbolic link,
#   RUN a finished 2-step run of good.yaml, DAMAGED that run with its checkpoint damaged as
#   `damage` says (see the test), and a word naming a file here by its path here.

# ----------------------------------------------------------------- YAML itself
n_deep_nesting.yaml: {line: 3, contains: ["nesting deeper than 100 levels"]}
n_billion_laughs.yaml: {line: 11, contains: ["aliases expand to more than"]}
n_python_tag_list.yaml:
  {line: 2, key: populations, contains: ["tag '!!python/object/apply:os.system'", "not allowed"]}
n_python_tag_map.yaml:
  {line: 3, key: populations.image, contains: ["tag '!!python/object:collections.OrderedDict'"]}

# ----------------------------------------------------------------- numbers
c_5000_digit_steps.yaml: {line: 2, key: run.steps, contains: ["5001 digits"]}
c_400_digit_lambda.yaml:
  {line: 5, key: populations.flow.unit.lambda, contains: ["magnitude at most", "400 digits"]}
lambda_1e308:
  {argv: [run, good.yaml, --set, populations.flow.unit.lambda=1e308, --out, OUT],
   file: --set, key: populations.flow.unit.lambda, contains: ["magnitude", "1e+308"]}
steps_1e308:
  {argv: [run, good.yaml, --set, run.steps=1e308, --out, OUT], file: --set, key: run.steps,
   contains: ["expected a whole number of at most"]}
max_bytes_1e308:
  {argv: [run, good.yaml, --set, "limits={max_bytes: 1e308}", --out, OUT], file: --set,
   key: limits.max_bytes, contains: ["magnitude"]}
lambda_nan:
  {argv: [run, good.yaml, --set, populations.flow.unit.lambda=.nan, --out, OUT], file: --set,
   key: populations.flow.unit.lambda, contains: ["finite"]}
delta_1e308:
  {argv: [run, foe_plane, --set, links.line_votes.delta=1e308, --out, OUT], file: --set,
   key: links.line_votes.delta, contains: ["magnitude"]}
chunk_1e308:
  {argv: [run, foe_plane, --set, links.line_votes.chunk=1e308, --out, OUT], file: --set,
   key: links.line_votes.chunk, contains: ["whole number of at most"]}
min_separation_1e308:
  {argv: [run, foe_plane, --set, links.foe_star.min_separation=1e308, --out, OUT],
   file: --set, key: links.foe_star.min_separation, contains: ["whole number of at most"]}
range_1e308:
  {argv: [run, foe_plane, --set, "populations.foe.axes.0.range=[0, 1e308]", --out, OUT],
   file: --set, key: populations.foe.axes.0.range.1, contains: ["magnitude"]}
constraint_weight_nan:
  {argv: [run, foe_plane, --set, links.line_votes.weight=.nan, --out, OUT], file: --set,
   key: links.line_votes.weight, contains: ["finite"]}

# ----------------------------------------------------------------- sizes before allocating
zero_size_frames:
  {argv: [run, good.yaml, --set, "stimulus.shape=[0, 16]", --out, OUT], file: --set,
   key: stimulus.shape, contains: [">= 2, got 0"]}
huge_frames:
  {argv: [run, good.yaml, --set, "stimulus.shape=[6500, 6500]", --out, OUT], file: good.yaml,
   line: 3, key: stimulus, contains: ["stimulus too large", "limits.max_bytes"]}
billion_frames:
  {argv: [run, good.yaml, --set, stimulus.n_frames=1000000000, --out, OUT], file: good.yaml,
   line: 3, key: stimulus, contains: ["stimulus too large"]}
c_npz_huge_header.yaml:
  {file: huge_header.npz, key: frames, contains: ["declares", "limits.max_bytes"]}
c_npz_bomb.yaml: {file: bomb.npz, key: frames, contains: ["declares", "limits.max_bytes"]}
c_npz_dev_zero.yaml: {line: 2, key: stimulus.path, contains: ["not a regular file"]}
c_mask_parameter_onto_retina.yaml:
  {file: n_mask_parameter_onto_retina.yaml, line: 15, key: links.cut, contains: ["shape mismatch"],
   commands: [validate, run]}
c_truth_frame_beyond.yaml:
  {line: 5, key: metrics.truth_frame, contains: ["beyond", "1 frame"]}

# ----------------------------------------------------------------- nothing outside the run
c_figure_outside.yaml: {line: 6, key: figures.0.file, contains: ["plain file name"]}
c_figure_absolute.yaml: {line: 7, key: figures.1.file, contains: ["plain file name"]}
name_escapes:
  {argv: [run, c_name_escapes.yaml], file: c_name_escapes.yaml, line: 1, key: name,
   contains: ["not a plain folder name"]}
out_empty: {argv: [run, good.yaml, --out, ""], file: null, key: --out, contains: ["is empty"]}
out_proc: {argv: [run, good.yaml, --out, /proc/netsim_run], file: /proc/netsim_run, key: --out,
           contains: ["/proc"]}
out_sys: {argv: [run, good.yaml, --out, /sys/netsim_run], file: /sys/netsim_run, key: --out,
          contains: ["/sys"]}
out_dangling: {argv: [run, good.yaml, --out, DANGLING], file: dangling, key: --out,
               contains: ["dangling symbolic link"]}
out_file: {argv: [run, good.yaml, --out, FILE], file: plain.txt, key: --out,
           contains: ["is a file"]}
out_under_file: {argv: [run, good.yaml, --out, FILE/run], file: plain.txt/run, key: --out,
                 contains: ["is a file"]}
figures_out_file: {argv: [figures, --out, FILE], file: plain.txt, key: --out,
                   contains: ["is a file"]}

# ----------------------------------------------------------------- damaged checkpoints
checkpoint_no_meta:
  {argv: [run, --resume, DAMAGED], damage: no_meta, file: checkpoint.npz, key: meta,
   contains: ["missing"]}
checkpoint_meta_not_json:
  {argv: [run, --resume, DAMAGED], damage: meta_not_json, file: checkpoint.npz, key: meta,
   contains: ["not JSON"]}
checkpoint_meta_missing_key:
  {argv: [inspect, DAMAGED, --unit, "flow[1,1]"], damage: meta_no_rng, file: checkpoint.npz,
   key: meta, contains: ["rng"]}
checkpoint_state_shape:
  {argv: [run, --resume, DAMAGED], damage: state_shape, file: checkpoint.npz,
   key: state/flow, contains: ["shape"]}
checkpoint_state_dtype:
  {argv: [run, --resume, DAMAGED], damage: state_dtype, file: checkpoint.npz,
   key: state/flow, contains: ["dtype"]}
checkpoint_truncated:
  {argv: [run, --resume, DAMAGED], damage: truncated, file: checkpoint.npz,
   contains: ["not a readable checkpoint"]}
checkpoint_bad_steps:
  {argv: [run, --resume, DAMAGED], damage: negative_steps, file: checkpoint.npz, key: meta,
   contains: ["n_steps"]}
checkpoint_huge_member:
  {argv: [run, --resume, DAMAGED], damage: huge_member, file: checkpoint.npz, key: state/flow,
   contains: ["shape"]}

# ----------------------------------------------------------------- messages that point the right way
config_is_a_folder:
  {argv: [run, broken_dir, --out, OUT], file: broken_dir, contains: ["is a directory"]}
network_given_to_run:
  {argv: [run, n_mask_parameter_onto_retina.yaml, --out, OUT],
   file: n_mask_parameter_onto_retina.yaml, contains: ["is a network file", "takes a config"]}
set_missing_unit:
  {argv: [run, good.yaml, --set, populations.flow.lambda=1.0, --out, OUT], file: --set,
   key: populations.flow.lambda, contains: ["unknown key"], suggest: unit.lambda}
unknown_unit_function_says_import:
  {argv: [run, good.yaml, --set, populations.flow.unit.function=leaky_sum, --out, OUT],
   file: --set, key: populations.flow.unit.function, contains: ["--import"]}
