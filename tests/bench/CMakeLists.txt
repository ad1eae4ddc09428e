# SPDX-License-Identifier: Apache-2.0
# Every *.cmake fragment in this folder adds its own test or benchmark targets, so that independent
# parts of the pipeline keep independent build descriptions.
file(GLOB fragments CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
list(SORT fragments)
foreach(fragment ${fragments})
  include(${fragment})
endforeach()
