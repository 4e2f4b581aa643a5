# A config with a misspelled key in the mode's curve.
schema_version: 1
modes:
  - plugin: success
    curve: { plugin: mountain, half_lfe: 0.5 }
