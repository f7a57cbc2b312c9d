ferro_library(ferro_mpc)
# SuiteSparse LDL factorises the NMPC's KKT systems behind Ipopt's MA27 interface (ldl_ma27.hpp).
find_library(FERRO_LDL_LIBRARY ldl REQUIRED)
target_link_libraries(ferro_mpc PUBLIC ferro_control ferro_model PkgConfig::IPOPT PRIVATE ${FERRO_LDL_LIBRARY} fmt::fmt)
