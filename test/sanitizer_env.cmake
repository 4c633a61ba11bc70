# Included by ctest in sanitizer builds: the fontconfig suppression for every test.
set(ENV{LSAN_OPTIONS} "suppressions=${CMAKE_CURRENT_LIST_DIR}/lsan.supp")
