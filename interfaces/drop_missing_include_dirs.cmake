# CMAKE_PROJECT_INCLUDE for the interface builds. The message wheels from PyPI export
# `*__rosidl_generator_py` targets whose include directories are their build machine's
# (/opt/python/...); CMake refuses to generate with an imported target that names a missing
# directory. At the end of the configure step, drop such directories from every imported
# target of the top directory; the installed files are left as they are.
function(_vsa_drop_missing_include_dirs)
  get_directory_property(targets DIRECTORY "${CMAKE_SOURCE_DIR}" IMPORTED_TARGETS)
  foreach(target IN LISTS targets)
    get_target_property(dirs ${target} INTERFACE_INCLUDE_DIRECTORIES)
    if(NOT dirs)
      continue()
    endif()
    set(kept "")
    foreach(dir IN LISTS dirs)
      if(dir MATCHES "\\$<" OR EXISTS "${dir}")
        list(APPEND kept "${dir}")
      endif()
    endforeach()
    set_target_properties(${target} PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${kept}")
  endforeach()
endfunction()
cmake_language(DEFER DIRECTORY "${CMAKE_SOURCE_DIR}" CALL _vsa_drop_missing_include_dirs)
