# mission: grid, headings and mask, sensor, log-odds TPM, GCS fusion; the search-cycle handlers
# on the des kernel, classical search policies and completion lower bounds (MODEL §3).
cosearch_add_module(NAME mission
  SOURCES bounds.cpp config.cpp fusion.cpp grid.cpp policies.cpp search_mission.cpp sensor.cpp tpm.cpp
    upload_link.cpp
  DEPS des
  LIBS fmt::fmt)
