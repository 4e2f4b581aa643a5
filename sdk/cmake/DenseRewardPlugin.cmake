# densereward_add_plugin(NAME SOURCES src... [LINK libs...] [ALIASES plugin...])
#
# Builds a DenseReward plugin: a MODULE library named densereward_<NAME>.so, linked against the
# SDK only, with hidden visibility (only the entry point is exported) and no undefined symbols,
# installed to lib/densereward/plugins (override with DENSEREWARD_PLUGIN_INSTALL_DIR).
# ALIASES: the library's other plugin names, each a symbolic link densereward_<alias>.so beside
# it, so that a host that loads libraries by plugin name (the Python bindings) finds them without
# loading every library.
function(densereward_add_plugin NAME)
  cmake_parse_arguments(ARG "" "" "SOURCES;LINK;ALIASES" ${ARGN})
  if(NOT ARG_SOURCES)
    message(FATAL_ERROR "densereward_add_plugin(${NAME}): SOURCES is required")
  endif()
  set(target densereward_${NAME})
  add_library(${target} MODULE ${ARG_SOURCES})
  target_link_libraries(${target} PRIVATE DenseReward::sdk ${ARG_LINK})
  set_target_properties(${target} PROPERTIES
    PREFIX ""
    CXX_VISIBILITY_PRESET hidden
    VISIBILITY_INLINES_HIDDEN ON)
  if(NOT DENSEREWARD_FUZZ)  # (clang's static sanitizer runtimes live in the fuzz executables)
    target_link_options(${target} PRIVATE -Wl,--no-undefined)
  endif()
  if(DENSEREWARD_WARNINGS_AS_ERRORS)
    target_compile_options(${target} PRIVATE -Wall -Wextra -Werror)
  endif()
  if(DENSEREWARD_PLUGIN_OUTPUT_DIR)
    set_target_properties(${target} PROPERTIES LIBRARY_OUTPUT_DIRECTORY "${DENSEREWARD_PLUGIN_OUTPUT_DIR}")
  endif()
  if(NOT DENSEREWARD_PLUGIN_INSTALL_DIR)
    set(DENSEREWARD_PLUGIN_INSTALL_DIR "lib/densereward/plugins")
  endif()
  install(TARGETS ${target} LIBRARY DESTINATION "${DENSEREWARD_PLUGIN_INSTALL_DIR}")
  foreach(alias ${ARG_ALIASES})
    add_custom_command(TARGET ${target} POST_BUILD
      COMMAND ${CMAKE_COMMAND} -E create_symlink ${target}.so densereward_${alias}.so
      WORKING_DIRECTORY $<TARGET_FILE_DIR:${target}> VERBATIM)
    # A wheel cannot hold a symbolic link (pip would unpack a second copy of the library, and two
    # libraries registering one name are refused), so a wheel has none: the registry finds an alias
    # by scanning the plugin folder.
    if(NOT SKBUILD)
      install(CODE "execute_process(COMMAND \${CMAKE_COMMAND} -E create_symlink ${target}.so densereward_${alias}.so
        WORKING_DIRECTORY \$ENV{DESTDIR}\${CMAKE_INSTALL_PREFIX}/${DENSEREWARD_PLUGIN_INSTALL_DIR})")
    endif()
  endforeach()
endfunction()
