# The default pipeline. Sections grow as the product does; `densereward config show` prints every
# key with its default, and `densereward plugins describe NAME` documents a plugin's keys.
schema_version: 1
modes:
  - plugin: success
    weight: 1
    curve: { plugin: monotonic }
scorer: { plugin: time_linear }
