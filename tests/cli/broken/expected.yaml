# What `netsim validate` / `netsim run --out DIR` must say for each broken input.
#
# Every case: exit code 2, exactly one line on stderr, no traceback, nothing written to
# the run directory.  The line must hold `FILE:LINE: KEY: ` (the parts given here; `file`
# defaults to the case's own file name, `file: null` means no file applies), every string
# of `contains`, and "(did you mean 'SUGGEST'?)" when `suggest` is given.
#
# commands: validate (the file itself), run (`netsim run FILE --out DIR`; a network file
#   is run through a one-line config naming it, and the error must still name the network
#   file).  Default: both.
# xfail: a known bug (the case is expected to fail until it is fixed; strict).
# argv: an explicit command line instead (OUT is replaced by a fresh run directory);
#   `good.yaml` is a valid config these cases break from the command line.

# ----------------------------------------------------------------- YAML syntax
n_malformed_yaml.yaml: {line: 5, contains: ["malformed YAML"]}
n_bad_indent.yaml: {line: 6, contains: ["malformed YAML"]}
n_duplicate_key.yaml: {line: 7, key: populations.image, contains: ["duplicate key"]}
n_top_is_list.yaml: {line: 1, contains: ["expected a mapping"]}
n_empty.yaml: {line: 1, contains: ["expected a mapping"]}
n_not_utf8.yaml: {contains: ["cannot read file", "utf-8"]}

# ----------------------------------------------------------------- unknown keys and names
n_unknown_top_key.yaml:
  {line: 3, key: populatoins, contains: ["unknown key"], suggest: populations}
n_unknown_population_key.yaml:
  {line: 6, key: populations.image.feilds, contains: ["unknown key"], suggest: fields}
n_unknown_population_kind.yaml:
  {line: 5, key: populations.image.kind, contains: ["retinotopc"], suggest: retinotopic}
n_unknown_unit_function.yaml:
  {line: 7, key: populations.flow.unit.function, contains: ["unknown function 'horn_shunck'"],
   suggest: horn_schunck}
n_unknown_unit_param.yaml:
  {line: 9, key: populations.flow.unit.lamda, contains: ["unknown key"], suggest: lambda}
n_unknown_site_function.yaml:
  {line: 7, key: populations.pool.sites.input.function, contains: ["'maen'"], suggest: mean}
n_unknown_link_kind.yaml:
  {line: 8, key: links.ab.kind, contains: ["unknown kind 'stencill'"], suggest: stencil}
n_bad_dtype.yaml: {line: 2, key: dtype, contains: ["float16"], suggest: float64}
n_mask_unknown_rule.yaml: {line: 12, key: links.cut.rule, contains: ["'smae'"], suggest: same}
c_unknown_key.yaml: {line: 2, key: stimuls, contains: ["unknown key"], suggest: stimulus}
c_unknown_stimulus.yaml:
  {line: 3, key: stimulus.kind, contains: ["sinusiod1"], suggest: sinusoid1}
c_unknown_stimulus_param.yaml:
  {line: 4, key: stimulus.shpae, contains: ["unknown key"], suggest: shape}
c_override_unknown_variant.yaml:
  {line: 5, key: populations.gradient.unit.variant, contains: ["'modifed'"], suggest: modified}

# ----------------------------------------------------------------- wrong types and values
n_fields_wrong_type.yaml:
  {line: 6, key: populations.image.fields, contains: ["expected a list", "number 3"]}
n_unit_param_wrong_type.yaml:
  {line: 9, key: populations.flow.unit.lambda, contains: ["expected a number"]}
n_unit_missing_field.yaml:
  {line: 6, key: populations.flow.fields, contains: ["horn_schunck", "missing v"]}
n_bad_retina.yaml: {line: 2, key: retina, contains: ["[8, -8]"]}
n_bins_not_integer.yaml:
  {line: 8, key: populations.depth.axis.bins, contains: ["whole number", "12.5"]}
n_empty_range.yaml: {line: 7, key: populations.depth.axis.range, contains: ["low < high"]}
c_steps_wrong_type.yaml: {line: 5, key: run.steps, contains: ["whole number", "'ten'"]}
c_negative_steps.yaml: {line: 5, key: run.steps, contains: [">= 0", "-5"]}
c_bad_stimulus_value.yaml: {line: 4, key: stimulus.shape, contains: ["-4"]}
c_probe_every_zero.yaml: {line: 6, key: probes.0.every, contains: ["> 0"]}
c_network_wrong_type.yaml: {line: 1, key: network, contains: ["path of a network file"]}
c_input_population_has_unit.yaml:
  {line: 4, key: input.population, contains: ["'flow' has a unit function"]}

# ----------------------------------------------------------------- non-positive bins, non-finite numbers
n_nonpositive_bins.yaml: {line: 7, key: populations.omega.axes.1.bins, contains: ["> 0", "found 0"]}
n_nan_weight.yaml: {line: 11, key: links.ab.weight, contains: ["finite", "nan"]}
n_inf_range.yaml: {line: 7, key: populations.depth.axis.range.1, contains: ["finite", "inf"]}
c_override_nan.yaml: {line: 5, key: populations.flow.unit.lambda, contains: ["finite", "nan"]}

# ----------------------------------------------------------------- missing populations, sites, fields, families
n_link_missing_source.yaml:
  {line: 9, key: links.feed.from, contains: ["no population named 'imgae'"], suggest: image}
n_link_missing_target.yaml:
  {line: 10, key: links.feed.to, contains: ["no population named 'polo'"], suggest: pool}
n_link_missing_site.yaml:
  {line: 10, key: links.feed.to, contains: ["has no site 'inptu'"], suggest: input}
n_link_target_without_site.yaml:
  {line: 7, key: links.feed.to, contains: ["'population.site'", "'pool'"]}
n_link_missing_field.yaml:
  {line: 10, key: links.feed.fields.1, contains: ["has no field 'f2'"]}
n_link_missing_required.yaml: {line: 7, key: links.feed.to, contains: ["missing required key"]}
n_mask_missing_family.yaml:
  {line: 11, key: links.cut.to, contains: ["no link family named 'agv'"], suggest: avg}
c_probe_missing_population.yaml:
  {line: 5, key: probes.0.population, contains: ["no population named 'flwo'"], suggest: flow}
c_probe_missing_field.yaml:
  {line: 6, key: probes.0.fields.1, contains: ["has no field 'w'"]}
c_override_missing_parent.yaml:
  {line: 5, key: populations.flwo.unit.lambda, contains: ["no key 'flwo'"], suggest: flow}
c_metrics_without_stimulus.yaml: {line: 4, key: metrics, contains: ["need a stimulus"]}

# ----------------------------------------------------------------- shape mismatches
n_one_to_one_shape_mismatch.yaml:
  {line: 7, key: links.ab, contains: ["shape mismatch", "[4, 4]", "[4, 5]"]}
n_stencil_offset_length.yaml:
  {line: 12, key: links.avg.offsets.1, contains: ["[1, 0, 0]", "3 entries", "2 axes"]}
n_stencil_weight_count.yaml:
  {line: 11, key: links.avg.weights, contains: ["3 weights for 2 offsets"]}
n_weights_matrix_shape.yaml:
  {line: 15, key: links.ab.matrix, contains: ["shape mismatch", "2 x 3", "2 x 2"]}
n_weights_ragged_matrix.yaml: {line: 15, key: links.ab.matrix, contains: ["different lengths"]}
n_weights_file_shape.yaml:
  {commands: [run], line: 15, key: links.ab.file, contains: ["3 x 3", "2 x 2"]}
n_weights_file_missing.yaml:
  {line: 15, key: links.ab.file, contains: ["not found", "no_such_weights.npz"]}
c_weights_file_shape.yaml:
  {file: n_weights_file_shape.yaml, line: 15, key: links.ab.file, contains: ["3 x 3"]}
c_weights_file_missing.yaml:
  {file: n_weights_file_missing.yaml, line: 15, key: links.ab.file, contains: ["not found"]}
c_retina_mismatch.yaml: {line: 4, key: stimulus, contains: ["[100, 100]", "[10, 10]"]}

# ----------------------------------------------------------------- too large to allocate
n_too_large.yaml:
  {line: 3, key: populations.hough,
   contains: ["too large", "100,000,000,000,000,000,000 units",
              "3,200,000,000,000,000,000,000 bytes", "decompose"]}
c_too_large_network.yaml:
  {file: n_too_large.yaml, line: 3, key: populations.hough,
   contains: ["too large", "100,000,000,000,000,000,000 units"]}
c_too_large.yaml:  # an inline network: its keys are located in the config itself
  {line: 6, key: populations.image,
   contains: ["too large", "20,000 units", "800,000 bytes", "100,000 bytes", "limits.max_bytes"]}

# ----------------------------------------------------------------- external files
c_missing_network_file.yaml: {line: 2, key: network, contains: ["no_such_network.yaml", "not found"]}
c_npz_bad_key.yaml: {file: bad_key.npz, key: flwo, contains: ["unknown key 'flwo'"], suggest: flow}
c_npz_bad_shape.yaml: {file: bad_shape.npz, key: frames, contains: ["(2, 8)", "(T, H, W)"]}
c_npz_not_an_archive.yaml: {file: not_an_archive.npz, contains: ["not an .npz archive"]}
c_npz_missing_file.yaml:
  {line: 4, key: stimulus.path, contains: ["file not found", "no_such_file.npz"]}
missing_config:
  {argv: [run, no_such_config.yaml, --out, OUT], file: no_such_config.yaml,
   contains: ["does not exist"]}
resume_without_checkpoint:
  {argv: [run, good.yaml, --resume, OUT], key: --resume, file: run_dir,
   contains: ["no checkpoint.npz"]}

# ----------------------------------------------------------------- bad --set
set_without_equals:
  {argv: [run, good.yaml, --set, run.steps, --out, OUT], file: null, key: --set,
   contains: ["expected KEY=VALUE", "'run.steps'"]}
set_bad_path:
  {argv: [run, good.yaml, --set, "run..steps=3", --out, OUT], file: null, key: --set,
   contains: ["not a dotted key path"]}
set_invalid_yaml:
  {argv: [run, good.yaml, --set, "run.steps=[1,", --out, OUT], file: null, key: --set,
   contains: ["not valid YAML"]}
set_missing_parent:
  {argv: [run, good.yaml, --set, stimulus.foo.bar=1, --out, OUT], file: "--set",
   key: stimulus.foo.bar, contains: ["no key 'foo'"]}
set_missing_parent_network:
  {argv: [run, good.yaml, --set, populations.flwo.unit.lambda=1, --out, OUT], file: "--set",
   key: populations.flwo.unit.lambda, contains: ["no key 'flwo'"], suggest: flow}
set_unknown_key:
  {argv: [run, good.yaml, --set, run.stepz=3, --out, OUT], file: "--set", key: run.stepz,
   contains: ["unknown key"], suggest: steps}
set_wrong_type:
  {argv: [run, good.yaml, --set, populations.flow.unit.lambda=abc, --out, OUT], file: "--set",
   key: populations.flow.unit.lambda, contains: ["expected a number", "'abc'"]}
set_non_finite:
  {argv: [validate, good.yaml, --set, populations.flow.unit.lambda=.inf], file: "--set",
   key: populations.flow.unit.lambda, contains: ["finite"]}
set_index_outside_list:
  {argv: [run, good.yaml, --set, links.avg.weights.9=1, --out, OUT], file: "--set",
   key: links.avg.weights.9, contains: ["index 9 is outside the list of 8"]}
set_into_scalar:
  {argv: [run, good.yaml, --set, run.steps.x=1, --out, OUT], file: "--set", key: run.steps.x,
   contains: ["'run.steps' is not a mapping"]}

# ----------------------------------------------------------------- regressions found by the fuzz test
n_readout_values_from_retinotopic.yaml:  # was a ValueError (shape of a retina-input population)
  {line: 12, key: links.best.values_from, contains: ["'image' must have the axes of 'votes'"]}
