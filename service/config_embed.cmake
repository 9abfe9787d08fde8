# Writes a C++ source that holds a YAML file as a raw string literal (run with cmake -P).
#   cmake -DINPUT=config/icub.yaml -DOUTPUT=embedded_config.cpp [-DFUNCTION=Name] -P config_embed.cmake
# Used by the wbe service so that the binary carries its default configuration and the motor
# description it names (service/config.hpp: EmbeddedDefaultConfigText, EmbeddedMotorsText).
# FUNCTION is the name of the generated function (default EmbeddedDefaultConfigText).
if(NOT DEFINED INPUT OR NOT DEFINED OUTPUT)
  message(FATAL_ERROR "config_embed.cmake: set INPUT and OUTPUT")
endif()
if(NOT DEFINED FUNCTION)
  set(FUNCTION EmbeddedDefaultConfigText)
endif()
file(READ "${INPUT}" text)
set(delimiter "wbe_yaml")
string(FIND "${text}" ")${delimiter}\"" clash)
if(NOT clash EQUAL -1)
  message(FATAL_ERROR "${INPUT}: contains )${delimiter}\", which ends the raw string literal")
endif()
file(WRITE "${OUTPUT}.tmp"
  "// Generated from ${INPUT} by service/config_embed.cmake. Do not edit.\n"
  "#include <string_view>\n\n"
  "#include \"service/config.hpp\"\n\n"
  "namespace wbe::service {\n"
  "namespace {\n"
  "constexpr char kText[] = R\"${delimiter}(${text})${delimiter}\";\n"
  "}  // namespace\n\n"
  "std::string_view ${FUNCTION}() { return {kText, sizeof(kText) - 1}; }\n\n"
  "}  // namespace wbe::service\n")
file(COPY_FILE "${OUTPUT}.tmp" "${OUTPUT}" ONLY_IF_DIFFERENT)
file(REMOVE "${OUTPUT}.tmp")
