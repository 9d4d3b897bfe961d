# Tests of the DroneCAN codec in can/dronecan/. Pure code: they run on the host.
qrecover_add_gtest(dronecan_test
  SOURCES
    ArmingStatusTest.cpp
    BitStreamTest.cpp
    Crc16Test.cpp
    EscStatusTest.cpp
    Float16Test.cpp
    FrameIdTest.cpp
    MessageCodecTest.cpp
    NodeStatusTest.cpp
    RawCommandTest.cpp
    ReassemblerFuzzTest.cpp
    ReassemblerTest.cpp
    ReferenceDecoderTest.cpp
    TailByteTest.cpp
    TransferEncoderTest.cpp
    TransferIdTest.cpp
  LIBS qrecover_dronecan
  LABELS unit)
