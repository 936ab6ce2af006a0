# landopt-doc-tables (doc_tables.c): the Markdown tables of the option rows, for the documents.
# The build writes them to build/doc-tables/; `cmake --build build --target doc-tables` rewrites
# the generated blocks of api/FORMATS.md and server/README.md; tests/integration/
# test_doc_tables.sh fails when a document's block differs from the rows.
add_executable(landopt-doc-tables doc_tables.c)
target_link_libraries(landopt-doc-tables PRIVATE landopt_server)
set(LO_DOC_TABLES job solver daemon)
set(LO_DOC_TABLE_FILES)
foreach(t ${LO_DOC_TABLES})
  set(out ${CMAKE_BINARY_DIR}/doc-tables/${t}.md)
  add_custom_command(OUTPUT ${out}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_BINARY_DIR}/doc-tables
    COMMAND landopt-doc-tables ${t} > ${out}
    DEPENDS landopt-doc-tables
    COMMENT "Generating doc-tables/${t}.md")
  list(APPEND LO_DOC_TABLE_FILES ${out})
endforeach()
add_custom_target(landopt_doc_tables ALL DEPENDS ${LO_DOC_TABLE_FILES})
add_custom_target(doc-tables
  COMMAND landopt-doc-tables --write ${CMAKE_SOURCE_DIR}/api/FORMATS.md
          ${CMAKE_SOURCE_DIR}/server/README.md
  DEPENDS landopt-doc-tables
  COMMENT "Rewriting the generated tables of api/FORMATS.md and server/README.md")
