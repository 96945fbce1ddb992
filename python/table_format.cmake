# cmake -DHEADER=runtime/include/flock/table_format.h -DOUT=.../flock/table_format.py -P table_format.cmake
# Writes the Python module flock.table_format: every numeric "#define FLOCK_TBL_<NAME> <value>"
# of the C header as NAME = value, and MAGIC, the magic number's bytes. The header is the one
# definition of the table format's constants; this module is made from it at build time.
file(STRINGS "${HEADER}" _lines REGEX "^#define FLOCK_TBL_[A-Z0-9_]+ +[0-9]")
set(_py "\"\"\"The policy table format's constants (docs/table-format.md), made at build time from\n")
string(APPEND _py "runtime/include/flock/table_format.h by python/table_format.cmake: do not edit.\"\"\"\n")
set(_n 0)
foreach(_l IN LISTS _lines)
  if(NOT _l MATCHES "^#define FLOCK_TBL_([A-Z0-9_]+) +(0x[0-9A-Fa-f]+|[0-9]+\\.[0-9]+|[0-9]+)u?( |$)")
    message(FATAL_ERROR "table_format.cmake: cannot read '${_l}' in ${HEADER}")
  endif()
  string(APPEND _py "${CMAKE_MATCH_1} = ${CMAKE_MATCH_2}\n")
  math(EXPR _n "${_n} + 1")
endforeach()
if(_n LESS 10 OR NOT _py MATCHES "\nMAGIC_BYTES = ")
  message(FATAL_ERROR "table_format.cmake: no table format constants in ${HEADER}")
endif()
string(APPEND _py "MAGIC = bytes(globals()[\"MAGIC_%d\" % i] for i in range(MAGIC_BYTES))\n")
file(WRITE "${OUT}.tmp" "${_py}")
file(RENAME "${OUT}.tmp" "${OUT}")
