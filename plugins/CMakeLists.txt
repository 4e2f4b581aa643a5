# One folder per plugin family, one shared object per plugin (or per small family of plugins).
add_subdirectory(curves/monotonic)
add_subdirectory(curves/mountain)
add_subdirectory(failure_modes/success)
add_subdirectory(scorers/baselines)
