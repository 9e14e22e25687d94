target_sources(patchwave_core PRIVATE crc32.cpp message.cpp sort.cpp trig.cpp)
