$schema: "https://json-schema.org/draft/2020-12/schema"
description: >
  Configuration of the sweep. Every key is documented here; unknown keys are errors.
  Units: grain diameter d = 1, grain mass m = 1, time t (MODEL.md).
type: object
additionalProperties: false
required: [grid, engine, regimes, fits, figures]
properties:
  grid:
    type: object
    additionalProperties: false
    required: [phi, force, seeds]
    properties:
      phi:
        description: packing fractions N (pi/6) / (lx ly lz), the study's definition
        type: array
        minItems: 1
        items: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 0.74}
      force:
        description: forces F on the top plate [m d / t^2], whole numbers
        type: array
        minItems: 1
        items: {type: number, minimum: 0, multipleOf: 1}
      seeds:
        description: random seeds; each cell is run once per seed
        type: array
        minItems: 1
        items: {type: integer, minimum: 0}
      ordered_starts:
        description: cells (phi x force) also run from the layered (ordered) start
        type: object
        additionalProperties: false
        default: {phi: [], force: []}
        properties:
          phi:
            type: array
            default: []
            items: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 0.74}
          force:
            type: array
            default: []
            items: {type: number, minimum: 0, multipleOf: 1}
  engine:
    description: >
      engine parameters shared by every run (python -m engine run --help lists them with units);
      phi, force, seed and start come from the grid
    type: object
    additionalProperties: false
    default: {}
    properties:
      t_max: {type: number, exclusiveMinimum: 0, description: "simulated time of each run [t]"}
      lx: {type: number, minimum: 3.9, description: "box length along x [d]"}
      ly: {type: number, minimum: 3.9, description: "box length along y [d]"}
      lz: {type: number, minimum: 2, description: "box height [d]"}
      dt: {type: number, exclusiveMinimum: 0, maximum: 0.0005, description: "time step [t]"}
      k_n: {type: number, exclusiveMinimum: 0}
      gamma_n: {type: number, minimum: 0}
      k_t: {type: number, exclusiveMinimum: 0}
      mu: {type: number, minimum: 0}
      plate_mass: {type: number, exclusiveMinimum: 0, description: "total top plate mass M [m]"}
      plate_area_fraction: {type: number, minimum: 0, maximum: 1.5}
      plate_height: {type: number, minimum: -2, maximum: 2, description: "h [d]"}
      plate_jitter: {type: number, minimum: 0, maximum: 0.5}
      overlap_tol: {type: number, exclusiveMinimum: 0}
      relax_max_iter: {type: integer, minimum: 0}
      skin: {type: number, exclusiveMinimum: 0}
      sample_every: {type: number, exclusiveMinimum: 0, description: "sampling interval [t]"}
      profile_every: {type: number, exclusiveMinimum: 0, description: "profile averaging window [t]"}
      profile_bins: {type: integer, minimum: 1}
      snapshot_times: {type: array, items: {type: number, minimum: 0}, description: "snapshot times [t]"}
      checkpoint_every: {type: number, minimum: 0, description: "checkpoint interval in simulated time [t]"}
  regimes:
    description: thresholds of the run classifier (engine/analysis/regimes.py)
    type: object
    additionalProperties: false
    properties:
      jam_velocity: {type: number, exclusiveMinimum: 0, default: 0.05, description: "below this final mean |v_shear| [d/t] a run is jammed"}
      order_psi6: {type: number, exclusiveMinimum: 0, maximum: 1, default: 0.7, description: "above this (running mean) psi6 a run is ordered"}
      final_window: {type: number, exclusiveMinimum: 0, maximum: 1, default: 0.5, description: "stationary window: this final fraction of the run"}
      smooth: {type: integer, minimum: 1, default: 5, description: "samples in psi6's running mean"}
  fits:
    type: object
    additionalProperties: false
    required: [bagnold_max_force, phi_min, phi_max]
    properties:
      bagnold_max_force: {type: number, exclusiveMinimum: 0, description: "eta ~ F^alpha is fitted over F <= this"}
      phi_min: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 0.74, description: "divergence fit window, lower phi"}
      phi_max: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 0.74, description: "divergence fit window, upper phi"}
      bootstrap: {type: integer, minimum: 1, default: 200, description: "bootstrap resamplings over seeds"}
      bootstrap_seed: {type: integer, minimum: 0, default: 0}
  figures:
    type: object
    additionalProperties: false
    required: [timeseries, sections, phi_scan_force]
    properties:
      timeseries:
        description: Fig. 1, v_shear(t) at one force for three phi
        type: object
        additionalProperties: false
        required: [force, phi]
        properties:
          force: {type: number}
          phi: {type: array, minItems: 1, items: {type: number}}
      sections:
        description: Fig. 2, the run whose snapshots are drawn (it must be in the grid)
        type: object
        additionalProperties: false
        required: [phi, force, seed, start]
        properties:
          phi: {type: number}
          force: {type: number}
          seed: {type: integer}
          start: {enum: [disordered, ordered]}
      phi_scan_force:
        description: Fig. 5, eta and S_k against 1/phi at this force
        type: number
