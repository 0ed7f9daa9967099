# The fuzz targets themselves build only with clang (scripts/fuzz.sh); what every build can check
# is that each one has its seed corpus and is run by the script.
add_test(NAME fuzz_corpus_complete COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/corpus_check.sh ${PROJECT_SOURCE_DIR})
