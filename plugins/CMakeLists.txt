# One folder per plugin family, one shared object per plugin (or per small family of plugins).
add_subdirectory(curves/monotonic)
add_subdirectory(curves/mountain)
add_subdirectory(failure_modes/success)
add_subdirectory(scorers/baselines)
add_subdirectory(common/mujoco)
add_subdirectory(physics/mujoco)
add_subdirectory(renderers/mujoco_gl)
add_subdirectory(planners/ompl)
