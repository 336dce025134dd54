# The pipeline's one config tree; the schema (types, defaults) is pipeline.config.PipelineConfig.
defaults:
  - pipeline_schema
  - task: ur5_pick
  - policy: bc_mlp
  - ib: none
  - optional preset: null
  - _self_
  - override hydra/job_logging: none
  - override hydra/hydra_logging: none

artifacts_root: artifacts

hydra:
  run:
    dir: .
  output_subdir: null
  job:
    chdir: false
  help:
    app_name: "python -m pipeline STAGE"
