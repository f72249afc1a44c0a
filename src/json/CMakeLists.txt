# The JSON front end (include/selfmotion/json.h), shared by selfmotion-plan,
# the benchmark and the tests.
add_library(selfmotion_json STATIC json.c)
target_link_libraries(selfmotion_json PUBLIC selfmotion::core PRIVATE cjson)
add_library(selfmotion::json ALIAS selfmotion_json)
