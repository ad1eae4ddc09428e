# SPDX-License-Identifier: Apache-2.0
# The bit-exact streaming model of the stereo pipeline: the oracle for the RTL and the fast engine.
add_library(glasses_model src/model.cpp)
target_include_directories(glasses_model PUBLIC include)
target_link_libraries(glasses_model PUBLIC glasses_stereo opencv_core PRIVATE glasses_warnings)
