# Random problems, for the tests and the quality benchmark.
add_library(selfmotion_problems STATIC random_problem.c)
target_include_directories(selfmotion_problems PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(selfmotion_problems PUBLIC selfmotion::internal)
add_library(selfmotion::problems ALIAS selfmotion_problems)
