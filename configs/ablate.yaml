# `densereward ablate configs/ablate.yaml`: the learned reward model's ablations on data the
# product generates (the paper's Tables 4 and 5, and a cross-source table it cannot make).
# Datasets, models and evaluations go to ablate.out; what is there already is reused, so an
# interrupted run continues where it stopped. Paths are relative to this file.
schema_version: 1
ablate:
  out: out/ablate
  train_config: all_modes.yaml          # MuJoCo, all six modes
  train_episodes_per_mode: 20
  seed: 1
  test_configs: [all_modes.yaml, bullet.yaml, simbody.yaml]   # the first is in-source
  test_episodes_per_mode: [4, 4, 2]     # Simbody takes about 2 minutes per episode
  imported_tests: []                    # datasets made elsewhere (`densereward label`), more test sources
  test_seed: 100001                     # the same scenes on every engine (seeds are hashed: no scene of seed 1)
  trainer_seeds: [0, 1, 2]              # every run three times; the tables give mean +- sd
  history: [0, 1, 2, 3]
  default_history: 2
  workers: 2
  camera: exterior
  baselines: [oracle, time_linear, constant]
trainer: { plugin: learned_trainer, epochs: 10, threads: 2, history_stride: 0.2, size: 64 }
