# The SQLite schema as numbered migration files, embedded into the server as raw
# strings by a build-time step (adding or editing a .sql file regenerates it).
file(GLOB schema_sql CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/[0-9][0-9][0-9][0-9]_*.sql)
set(embedded_cpp ${CMAKE_CURRENT_BINARY_DIR}/embedded_migrations.cpp)
add_custom_command(
  OUTPUT ${embedded_cpp}
  COMMAND ${CMAKE_COMMAND} -DSCHEMA_DIR=${CMAKE_CURRENT_SOURCE_DIR} -DOUTPUT=${embedded_cpp}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_migrations.cmake
  DEPENDS ${schema_sql} ${CMAKE_CURRENT_SOURCE_DIR}/embed_migrations.cmake
  COMMENT "Embedding schema migrations"
  VERBATIM)

add_library(shearflow_schema STATIC ${embedded_cpp})
target_include_directories(shearflow_schema PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
