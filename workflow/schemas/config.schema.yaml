$schema: "https://json-schema.org/draft/2020-12/schema"
description: >
  Configuration of the sweep. Every key is documented here; unknown keys are errors.
  Units: grain diameter d = 1, grain mass m = 1, time t (docs/model.md).
type: object
additionalProperties: false
required: [grid, engine, regimes, fits, figures]
$defs:
  forces:
    description: >
      the shear load, in one of three ways: `force`, the force F on this box's top plate;
      `stress`, the shear stress sigma = F / (lx ly); or `study_force`, the force on the
      study's 16 x 16 plate at the same stress, F = study_force lx ly / 256 (the study's F
      values mean its plate). Run files are named by F to 4 decimals.
    oneOf:
      - required: [force]
        not: {anyOf: [{required: [stress]}, {required: [study_force]}]}
      - required: [stress]
        not: {anyOf: [{required: [force]}, {required: [study_force]}]}
      - required: [study_force]
        not: {anyOf: [{required: [force]}, {required: [stress]}]}
  force_list:
    type: array
    items: {type: number, minimum: 0}
properties:
  grid:
    type: object
    additionalProperties: false
    required: [phi, seeds]
    $ref: "#/$defs/forces"
    properties:
      phi:
        description: packing fractions N (pi/6) / (lx ly lz), the study's definition
        type: array
        minItems: 1
        items: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 0.74}
      force: {$ref: "#/$defs/force_list", minItems: 1, description: "F on this box's plate [m d / t^2]"}
      stress: {$ref: "#/$defs/force_list", minItems: 1, description: "sigma = F / (lx ly) [m / (d t^2)]"}
      study_force: {$ref: "#/$defs/force_list", minItems: 1, description: "F on the study's 16 x 16 plate at the same stress [m d / t^2]"}
      seeds:
        description: random seeds; each cell is run once per seed
        type: array
        minItems: 1
        items: {type: integer, minimum: 0}
      ordered_starts:
        description: cells (phi x force) also run from the layered (ordered) start; forces as in the grid
        type: object
        additionalProperties: false
        default: {phi: [], force: []}
        properties:
          phi:
            type: array
            default: []
            items: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 0.74}
          force: {$ref: "#/$defs/force_list"}
          stress: {$ref: "#/$defs/force_list"}
          study_force: {$ref: "#/$defs/force_list"}
      extra_seeds:
        description: >
          more seeds for chosen cells (phi x force, from the `start` given), beyond the grid's
          `seeds`: where seeds scatter most (near phi_c, where a pair of walls shifts the
          viscosity by tens of percent) or a rare event is watched for; a cell already in the
          grid is not planned twice
        type: array
        default: []
        items:
          type: object
          additionalProperties: false
          required: [phi, seeds]
          $ref: "#/$defs/forces"
          properties:
            phi:
              type: array
              minItems: 1
              items: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 0.74}
            force: {$ref: "#/$defs/force_list", minItems: 1}
            stress: {$ref: "#/$defs/force_list", minItems: 1}
            study_force: {$ref: "#/$defs/force_list", minItems: 1}
            seeds:
              type: array
              minItems: 1
              items: {type: integer, minimum: 0}
            start: {enum: [disordered, ordered], default: disordered}
  engine:
    description: >
      engine parameters shared by every run (python -m engine run --help lists them with units);
      phi, force, seed and start come from the grid
    type: object
    additionalProperties: false
    default: {}
    properties:
      t_max: {type: number, exclusiveMinimum: 0, description: "simulated time of each run [t]; raising it and running again extends every run from its end state"}
      lx: {type: number, minimum: 3.9, description: "box length along x [d]"}
      ly: {type: number, minimum: 3.9, description: "box length along y [d]"}
      lz: {type: number, minimum: 2, description: "box height [d]"}
      dt: {type: number, exclusiveMinimum: 0, maximum: 0.0005, description: "time step [t]"}
      k_n: {type: number, exclusiveMinimum: 0}
      gamma_n: {type: number, minimum: 0}
      k_t: {type: number, exclusiveMinimum: 0}
      mu: {type: number, minimum: 0}
      plate_mass: {type: number, exclusiveMinimum: 0, description: "total top plate mass M [m]"}
      reading: {enum: [default, dense, dense-h0.475, dense-h0.45, mid-h0.35, mid-h0.425, dense-rough, literal], description: "named reading of the plates (engine/readings.py, docs/model.md) that the plate keys start from; plate keys given here win"}
      plate_area_fraction: {type: number, minimum: 0, maximum: 4}
      start_temperature: {type: number, minimum: 0, description: "grains start with Maxwell velocities of this temperature [m d^2 / t^2] (0: at rest)"}
      plate_height: {type: number, minimum: -2, maximum: 2, description: "h [d]"}
      plate_jitter: {type: number, minimum: 0, maximum: 0.5}
      overlap_tol: {type: number, exclusiveMinimum: 0, description: "largest overlap allowed in the relaxed start [d]"}
      overlap_limit: {type: number, minimum: 0, description: "a run whose largest overlap exceeds this ends with status overlap_exceeded, reported by the merge and left out of tables' numbers [d] (default 0.2; 0: never)"}
      relax_max_iter: {type: integer, minimum: 0}
      skin: {type: number, exclusiveMinimum: 0}
      sample_every: {type: number, exclusiveMinimum: 0, description: "sampling interval [t]"}
      profile_every: {type: number, exclusiveMinimum: 0, description: "profile averaging window [t]"}
      profile_bins: {type: integer, minimum: 1}
      snapshot_times: {type: array, items: {type: number, minimum: 0}, description: "snapshot times [t]"}
      snapshot_every: {type: number, minimum: 0, description: "also a snapshot every this much simulated time [t] (0: none)"}
      checkpoint_every: {type: number, minimum: 0, description: "checkpoint interval in simulated time [t]"}
  regimes:
    description: thresholds of the run classifier (engine/analysis/regimes.py)
    type: object
    additionalProperties: false
    properties:
      jam_velocity: {type: number, exclusiveMinimum: 0, default: 0.05, description: "below this final mean |v_shear| [d/t] a run is jammed; also the engine's arrest velocity"}
      arrest_time: {type: number, minimum: 0, default: 5, description: "the engine ends a run once the plate has stayed below jam_velocity and the grains' translational kinetic energy per grain below arrest_kinetic_energy this long [t] (0: never); such a run is jammed"}
      arrest_kinetic_energy: {type: number, exclusiveMinimum: 0, default: 0.001, description: "translational kinetic energy per grain below which the grains count as arrested (a grain spinning in place is not flow) [m d^2 / t^2]"}
      order_psi6: {type: number, exclusiveMinimum: 0, maximum: 1, default: 0.7, description: "above this (running mean) psi6 a run is ordered"}
      final_window: {type: number, exclusiveMinimum: 0, maximum: 1, default: 0.5, description: "stationary window: this final fraction of the run"}
      smooth: {type: integer, minimum: 1, default: 5, description: "samples in psi6's running mean"}
      ordering_horizon: {type: number, exclusiveMinimum: 0, default: 8000, description: "the ordering table quotes the fraction of a cell's disordered starts that its ordering rate says would order by this time (the study's runs: t = 8000) [t]"}
  stationarity:
    description: >
      when a flowing run's stationary part (pymbar's detect_equilibration on v_shear after the
      last regime change, engine/analysis/stationarity.py) is long enough to trust; a run that
      fails any of these is transient, and its cell is left out of the fits
    type: object
    additionalProperties: false
    default: {}
    properties:
      min_independent: {type: number, minimum: 1, default: 20, description: "independent samples (N / g) in the stationary part"}
      min_fraction: {type: number, minimum: 0, maximum: 1, default: 0.25, description: "the stationary part's share of the time since the last regime change"}
      max_drift: {type: number, exclusiveMinimum: 0, default: 3, description: "largest difference between the means of its two halves, in standard errors"}
  fits:
    description: power-law fits over stationary cells, weighted by their errors; forces are the study's (on its 16 x 16 plate)
    type: object
    additionalProperties: false
    required: [bagnold_max_study_force, phi_min, phi_max]
    properties:
      bagnold_max_study_force: {type: number, exclusiveMinimum: 0, description: "eta ~ F^alpha is fitted over study forces <= this"}
      phi_min: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 0.74, description: "divergence fit window, lower phi"}
      phi_max: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 0.74, description: "divergence fit window, upper phi"}
  figures:
    description: forces here are the study's (on its 16 x 16 plate at the runs' stress); the figures' F axes are too
    type: object
    additionalProperties: false
    required: [timeseries, sections, phi_scan_study_force]
    properties:
      timeseries:
        description: Fig. 1, v_shear(t) at one force for three phi
        type: object
        additionalProperties: false
        required: [study_force, phi]
        properties:
          study_force: {type: number}
          phi: {type: array, minItems: 1, items: {type: number}}
      sections:
        description: Fig. 2, the run whose snapshots are drawn (it must be in the grid)
        type: object
        additionalProperties: false
        required: [phi, study_force, seed, start]
        properties:
          phi: {type: number}
          study_force: {type: number}
          seed: {type: integer}
          start: {enum: [disordered, ordered]}
      phi_scan_study_force:
        description: Fig. 5, eta and S_k against 1/phi at this force
        type: number
