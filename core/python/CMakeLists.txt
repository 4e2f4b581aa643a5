# The `densereward` Python package: the pybind11 module _densereward (a thin front over the core) and
# the Python files beside it (the Gymnasium environment, the CLI's launcher). In the build tree it is
# assembled in <build>/python/densereward (PYTHONPATH=<build>/python); `cmake --install` puts it in the
# interpreter's dist-packages under the prefix; a wheel (`pip install .`, pyproject.toml) is the package
# itself, with the core, the plugins and the configs inside it.
set(PYBIND11_FINDPYTHON ON)
# Debian's interpreter (the one whose dist-packages the package installs to, and the test
# environment's) unless another is named with -DPython_EXECUTABLE=... (as scikit-build-core does).
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
find_package(pybind11 CONFIG QUIET)
if(NOT pybind11_FOUND)
  if(SKBUILD)
    message(FATAL_ERROR "DenseReward's Python package needs pybind11 and Python's headers (Debian: pybind11-dev "
                        "python3-dev). Install them with: sudo bash scripts/install_deps.sh (Debian 12)")
  endif()
  message(STATUS "DenseReward: Python bindings OFF (no pybind11; apt-get install pybind11-dev python3-dev)")
  return()
endif()
message(STATUS "DenseReward: Python bindings ON (Python ${Python_VERSION})")

set(DENSEREWARD_PYTHON_DIR "${CMAKE_BINARY_DIR}/python/densereward")
pybind11_add_module(_densereward NO_EXTRAS module.cpp)  # no LTO: one core-bound link less
# Its own translation unit: pybind11's headers stay out of the unity batches of the core.
set_target_properties(_densereward PROPERTIES UNITY_BUILD OFF
  LIBRARY_OUTPUT_DIRECTORY "${DENSEREWARD_PYTHON_DIR}"
  INSTALL_RPATH "$ORIGIN/../../..")
target_link_libraries(_densereward PRIVATE densereward_core)
target_compile_definitions(_densereward PRIVATE DENSEREWARD_VERSION="${PROJECT_VERSION}")
densereward_project_warnings(_densereward)

set(DENSEREWARD_PYTHON_FILES __init__.py _cli.py env.py expert.py)
foreach(f ${DENSEREWARD_PYTHON_FILES})
  configure_file(densereward/${f} ${DENSEREWARD_PYTHON_DIR}/${f} COPYONLY)
endforeach()
# Where the package finds its default configs and the `densereward` program: the build tree's here,
# relative to the package in an install.
set(DENSEREWARD_PACKAGE_CONFIG_DIR "${PROJECT_SOURCE_DIR}/configs")
set(DENSEREWARD_PACKAGE_CLI "${CMAKE_RUNTIME_OUTPUT_DIRECTORY}/densereward")
configure_file(densereward/_paths.py.in ${DENSEREWARD_PYTHON_DIR}/_paths.py @ONLY)
if(SKBUILD)
  # The wheel's prefix is the package folder (pyproject.toml: wheel.install-dir): site-packages/densereward
  # holds bin/, lib/ (the core and lib/densereward/plugins) and share/densereward/configs.
  set(DENSEREWARD_PYTHON_INSTALL_DIR ".")
  set(DENSEREWARD_PACKAGE_CONFIG_DIR "${CMAKE_INSTALL_DATADIR}/densereward/configs")
  set(DENSEREWARD_PACKAGE_CLI "${CMAKE_INSTALL_BINDIR}/densereward")
  set_target_properties(_densereward PROPERTIES INSTALL_RPATH "$ORIGIN/${CMAKE_INSTALL_LIBDIR}")
else()
  # <prefix>/lib/python3/dist-packages/densereward (Debian's layout for packages of every Python 3).
  set(DENSEREWARD_PYTHON_INSTALL_DIR "${CMAKE_INSTALL_LIBDIR}/python3/dist-packages/densereward")
  set(DENSEREWARD_PACKAGE_CONFIG_DIR "../../../../${CMAKE_INSTALL_DATADIR}/densereward/configs")
  set(DENSEREWARD_PACKAGE_CLI "../../../../${CMAKE_INSTALL_BINDIR}/densereward")
endif()
configure_file(densereward/_paths.py.in ${CMAKE_CURRENT_BINARY_DIR}/install/_paths.py @ONLY)

install(TARGETS _densereward LIBRARY DESTINATION ${DENSEREWARD_PYTHON_INSTALL_DIR})
foreach(f ${DENSEREWARD_PYTHON_FILES})
  install(FILES densereward/${f} DESTINATION ${DENSEREWARD_PYTHON_INSTALL_DIR})
endforeach()
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/install/_paths.py DESTINATION ${DENSEREWARD_PYTHON_INSTALL_DIR})
