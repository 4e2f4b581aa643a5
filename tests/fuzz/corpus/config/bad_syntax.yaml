schema_version: 1
modes:
  - plugin: success
    curve: { plugin: mountain
scorer: constant
