$schema: "https://json-schema.org/draft/2020-12/schema"
title: isph workflow configuration (config/config.yaml)
description: >
  Top level: the list of studies to build, job defaults, run-id aliases, one section per
  generic study ($defs/study) and free-form sections of other engineers' studies
  (bridge, splash, bench), which their own .smk files validate.  Every mapping rejects unknown
  keys, so a misspelt key fails with its name.
type: object
additionalProperties: false
required: [studies, scenes_dir, defaults]
properties:
  studies:
    description: sections built by the `quick` and `paper` targets
    type: array
    items: {type: string, pattern: "^[A-Za-z][A-Za-z0-9_]*$"}
    uniqueItems: true
  defaults:
    description: per-run job defaults (a study, suite or case may override each)
    type: object
    additionalProperties: false
    required: [threads, mem_mb, runtime]
    properties:
      threads: {$ref: "#/$defs/threads"}
      mem_mb: {$ref: "#/$defs/mem_mb"}
      runtime: {$ref: "#/$defs/runtime"}
  scenes_dir:
    description: folder of the scene files <scene>.yaml, relative to the repository
    type: string
    minLength: 1
  aliases:
    $ref: "#/$defs/aliases"

  # generic studies (workflow/rules/runs.smk + their own .smk for figures)
  elliptical: {$ref: "#/$defs/study"}
  hydrostatic: {$ref: "#/$defs/study"}
  drop_resolution: {$ref: "#/$defs/study"}
  sigma_scaling: {$ref: "#/$defs/study"}
  drop_3d: {$ref: "#/$defs/study"}
  drop_convergence: {$ref: "#/$defs/study"}
  contact_angle: {$ref: "#/$defs/study"}
  wetting: {$ref: "#/$defs/study"}
  capillary_rise: {$ref: "#/$defs/study"}
  slot_plug: {$ref: "#/$defs/study"}
  laplace: {$ref: "#/$defs/study"}
  stability: {$ref: "#/$defs/study"}
  free_surface_ellipse: {$ref: "#/$defs/study"}
  free_surface_drop: {$ref: "#/$defs/study"}
  pressure_gradient: {$ref: "#/$defs/study"}

  # other engineers' studies: validated by workflow/rules/<name>.smk itself
  bridge:
    description: liquid-bridge critical velocity (workflow/rules/bridge.smk)
    type: object
  splash:
    description: splash crown (workflow/rules/splash.smk)
    type: object
  bench:
    description: core benchmark (workflow/rules/bench.smk)
    type: object

$defs:
  threads: {type: integer, minimum: 1}
  mem_mb: {type: integer, minimum: 100}
  runtime:
    description: minutes (Slurm -t)
    type: integer
    minimum: 1

  aliases:
    description: short names of axes in run ids, e.g. numerics.h_ratio -> hr
    type: object
    propertyNames: {$ref: "#/$defs/axis_name"}
    additionalProperties: {type: string, pattern: "^[A-Za-z][A-Za-z0-9]*$"}

  axis_name:
    description: >
      an engine config key (`isph keys SCENE`), or one of the workflow's derived axes:
      resolution (numerics.dx = length / resolution), periods and frames_per_period
      (numerics.t_end and output.every in Rayleigh periods of the drop), name (of a
      case), threads / mem_mb / runtime (job resources of a case)
    type: string
    pattern: "^[a-z][a-z0-9_]*(\\.[a-z][a-z0-9_]*)*$"

  value:
    description: an engine config value
    type: [number, string, boolean, array, "null"]

  sets:
    description: engine config overrides (`isph run --set KEY=VALUE`) and derived axes
    type: object
    propertyNames: {$ref: "#/$defs/axis_name"}
    additionalProperties: {$ref: "#/$defs/value"}

  suite:
    description: one suite (quick or paper) of a study; runs = grid points x cases
    type: object
    additionalProperties: false
    properties:
      set: {$ref: "#/$defs/sets"}
      grid:
        description: axes whose product is swept
        type: object
        propertyNames: {$ref: "#/$defs/axis_name"}
        additionalProperties:
          type: array
          minItems: 1
          items: {$ref: "#/$defs/value"}
      cases:
        description: a list of runs (each crossed with the grid)
        type: array
        minItems: 1
        items:
          type: object
          propertyNames: {$ref: "#/$defs/axis_name"}
          properties:
            name: {type: string, pattern: "^[A-Za-z0-9][A-Za-z0-9_.-]*$"}
          additionalProperties: {$ref: "#/$defs/value"}
      threads: {$ref: "#/$defs/threads"}
      mem_mb: {$ref: "#/$defs/mem_mb"}
      runtime: {$ref: "#/$defs/runtime"}

  study:
    description: a generic study section
    type: object
    additionalProperties: false
    required: [scene, quick, paper]
    properties:
      scene:
        description: scene name; its file is config/scenes/<scene>.yaml
        type: string
        pattern: "^[a-z][a-z0-9_]*$"
      length:
        description: reference length [m] of the `resolution` axis
        type: number
        exclusiveMinimum: 0
      metrics:
        description: isph measure metrics (status is always measured); their time series feed the figures
        type: array
        items: {type: string}
        uniqueItems: true
      diagnostics:
        description: run diagnostics (isph.aggregate.DIAGNOSTICS)
        type: array
        items: {enum: [pressure_noise, spray, volume_change]}
        uniqueItems: true
      columns:
        description: dotted paths into a run's measurement (or a config key) for the table
        type: object
        additionalProperties: false
        properties:
          measured: {type: string}
          reference: {type: string}
          error: {type: string}
      target:
        description: "|error| a setting must meet (speed-vs-accuracy table); null = none"
        type: [number, "null"]
        minimum: 0
      stability_tolerance:
        description: a finished run with |error| above this is classed over-damped
        type: [number, "null"]
        exclusiveMinimum: 0
      aliases: {$ref: "#/$defs/aliases"}
      set: {$ref: "#/$defs/sets"}
      threads: {$ref: "#/$defs/threads"}
      mem_mb: {$ref: "#/$defs/mem_mb"}
      runtime: {$ref: "#/$defs/runtime"}
      quick: {$ref: "#/$defs/suite"}
      paper: {$ref: "#/$defs/suite"}
