# The JSON front end (include/selfmotion/json.h), shared by selfmotion-plan,
# the benchmark and the tests.
add_library(selfmotion_json STATIC json.c)
target_link_libraries(selfmotion_json PUBLIC selfmotion::core PRIVATE cjson)
set_target_properties(selfmotion_json PROPERTIES EXPORT_NAME json)
add_library(selfmotion::json ALIAS selfmotion_json)
install(TARGETS selfmotion_json EXPORT selfmotionTargets)
