# Selects a plugin library built for another ABI.
schema_version: 1
modes:
  - plugin: success
    curve: { plugin: abi_major_curve, library: abi_major.so }
