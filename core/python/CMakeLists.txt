# The `densereward` Python package: the pybind11 module _densereward (a thin front over the core) and
# the Python files beside it (the Gymnasium environment). In the build tree it is assembled in
# <build>/python/densereward (PYTHONPATH=<build>/python); it installs to the interpreter's
# dist-packages under the prefix.
set(PYBIND11_FINDPYTHON ON)
# Debian's interpreter (the one whose dist-packages the package installs to, and the test
# environment's) unless another is named with -DPython_EXECUTABLE=...
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
find_package(pybind11 CONFIG QUIET)
if(NOT pybind11_FOUND)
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
densereward_project_warnings(_densereward)

set(DENSEREWARD_PYTHON_FILES __init__.py env.py expert.py)
foreach(f ${DENSEREWARD_PYTHON_FILES})
  configure_file(densereward/${f} ${DENSEREWARD_PYTHON_DIR}/${f} COPYONLY)
endforeach()
# Where the package finds its default configs: the source tree's here, the installed share/ there.
set(DENSEREWARD_PACKAGE_CONFIG_DIR "${PROJECT_SOURCE_DIR}/configs")
configure_file(densereward/_paths.py.in ${DENSEREWARD_PYTHON_DIR}/_paths.py @ONLY)
set(DENSEREWARD_PACKAGE_CONFIG_DIR "../../../../${CMAKE_INSTALL_DATADIR}/densereward/configs")  # from <prefix>/lib/python3/dist-packages/densereward
configure_file(densereward/_paths.py.in ${CMAKE_CURRENT_BINARY_DIR}/install/_paths.py @ONLY)

# <prefix>/lib/python3/dist-packages/densereward (Debian's layout for packages of every Python 3).
set(DENSEREWARD_PYTHON_INSTALL_DIR "${CMAKE_INSTALL_LIBDIR}/python3/dist-packages/densereward")
install(TARGETS _densereward LIBRARY DESTINATION ${DENSEREWARD_PYTHON_INSTALL_DIR})
foreach(f ${DENSEREWARD_PYTHON_FILES})
  install(FILES densereward/${f} DESTINATION ${DENSEREWARD_PYTHON_INSTALL_DIR})
endforeach()
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/install/_paths.py DESTINATION ${DENSEREWARD_PYTHON_INSTALL_DIR})
