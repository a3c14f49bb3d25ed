# The EPOS4 object-dictionary entries vsa_ros uses (driver, emulator, commissioning): data
# type, CiA 306 access, PDO mapping, limits, factory default and (value) what the DCF's drive
# was configured to (its ParameterValue, where that differs). Facts extracted with
# 'python -m vsa_ros.epos4.dictionary FILE --out FILE' from the maxon-exported DCF named in
# 'source' (the file itself is maxon's and not copied here). Export your drive's EDS from
# EPOS Studio and extract it the same way to compare another firmware.
source:
  repository: github.com/Roboprotos/maxon_epos4_ros1
  path: maxon_epos4_ros_canopen/config/epos4_50_15_can_ec90flat_gp52c_mile800_node1.dcf
  commit: d2a7251431d06c7090afdb365396b1e799a0306f
  device: EPOS4 Module 50/15, product 0x65520000, revision 0x01700000, software version 0x0170, hardware version 0x6552
  exported_by: EPOS4 Device Driver 3.7.1.0 (maxon), 2021-09-14
  file: EPOS4_50_15_CAN_EC90FLAT_GP52C_MILE800_node1.dcf
entries:
  0x1000:0: {name: Device type, type: U32, access: ro, pdo: false, value: 131474}
  0x1001:0: {name: Error register, type: U8, access: ro, pdo: false, value: 0}
  0x1016:1: {name: Consumer 1 heartbeat time, type: U32, access: rw, pdo: false, default: 0}
  0x1017:0: {name: Producer heartbeat time, type: U16, access: rw, pdo: false, default: 0}
  0x1018:1: {name: Vendor ID, type: U32, access: ro, pdo: false, value: 251}
  0x1018:2: {name: Product code, type: U32, access: ro, pdo: false, value: 1699872768}
  0x1018:3: {name: Revision number, type: U32, access: ro, pdo: false, value: 24117248}
  0x1018:4: {name: Serial number, type: U32, access: ro, pdo: false, value: 687870753}
  0x1400:1: {name: COB-ID used by RxPDO 1, type: U32, access: rw, pdo: false, default: 512, value: 513}
  0x1400:2: {name: Transmission type RxPDO 1, type: U8, access: rw, pdo: false, default: 255, value: 1}
  0x1600:0: {name: Number of mapped objects in RxPDO 1, type: U8, access: rw, pdo: false, low: 0, high: 12, default: 1, value: 2}
  0x1600:1: {name: 1st mapped object in RxPDO 1, type: U32, access: rw, pdo: false, default: 1614807056}
  0x1600:2: {name: 2nd mapped object in RxPDO 1, type: U32, access: rw, pdo: false, default: 0, value: 1627324448}
  0x1800:1: {name: COB-ID used by TxPDO 1, type: U32, access: rw, pdo: false, default: 1073742208, value: 385}
  0x1800:2: {name: Transmission type TxPDO 1, type: U8, access: rw, pdo: false, default: 255, value: 1}
  0x1801:1: {name: COB-ID used by TxPDO 2, type: U32, access: rw, pdo: false, default: 3221226112, value: 641}
  0x1801:2: {name: Transmission type TxPDO 2, type: U8, access: rw, pdo: false, default: 255, value: 1}
  0x1802:1: {name: COB-ID used by TxPDO 3, type: U32, access: rw, pdo: false, default: 3221226368, value: 897}
  0x1802:2: {name: Transmission type TxPDO 3, type: U8, access: rw, pdo: false, default: 255, value: 1}
  0x1A00:0: {name: Number of mapped objects in TxPDO 1, type: U8, access: rw, pdo: false, low: 0, high: 12, default: 1, value: 2}
  0x1A00:1: {name: 1st mapped object in TxPDO 1, type: U32, access: rw, pdo: false, default: 1614872592}
  0x1A00:2: {name: 2nd mapped object in TxPDO 1, type: U32, access: rw, pdo: false, default: 0, value: 1616969736}
  0x1A01:0: {name: Number of mapped objects in TxPDO 2, type: U8, access: rw, pdo: false, low: 0, high: 12, default: 2}
  0x1A01:1: {name: 1st mapped object in TxPDO 2, type: U32, access: rw, pdo: false, default: 1614872592, value: 1617625120}
  0x1A01:2: {name: 2nd mapped object in TxPDO 2, type: U32, access: rw, pdo: false, default: 1616969736, value: 1617690656}
  0x1A01:3: {name: 3rd mapped object in TxPDO 2, type: U32, access: rw, pdo: false, default: 0}
  0x1A02:0: {name: Number of mapped objects in TxPDO 3, type: U8, access: rw, pdo: false, low: 0, high: 12, default: 2}
  0x1A02:1: {name: 1st mapped object in TxPDO 3, type: U32, access: rw, pdo: false, default: 1614872592, value: 1617166368}
  0x3000:5: {name: Main sensor resolution, type: U32, access: ro, pdo: false, value: 3200}
  0x3001:1: {name: Nominal current, type: U32, access: rww, pdo: true, low: 0, high: 15000, default: 15000, value: 4760}
  0x3001:2: {name: Output current limit, type: U32, access: rww, pdo: true, low: 0, high: 30000, default: 30000, value: 9520}
  0x3001:5: {name: Torque constant, type: U32, access: rw, pdo: false, low: 0, high: 10000000, default: 0, value: 107746}
  0x3010:1: {name: Digital incremental encoder 1 number of pulses, type: U32, access: rw, pdo: false, low: 16, high: 2500000, default: 500, value: 800}
  0x30D1:1: {name: Current actual value averaged, type: I32, access: ro, pdo: true, value: 0}
  0x30D1:2: {name: Current actual value, type: I32, access: ro, pdo: true, value: 0}
  0x3160:1: {name: Analog input 1 voltage, type: I16, access: ro, pdo: true, value: -42}
  0x3160:2: {name: Analog input 2 voltage, type: I16, access: ro, pdo: true, value: -42}
  0x603F:0: {name: Error code, type: U16, access: ro, pdo: true, value: 0}
  0x6040:0: {name: Controlword, type: U16, access: rw, pdo: true, default: 0}
  0x6041:0: {name: Statusword, type: U16, access: ro, pdo: true, value: 64}
  0x6060:0: {name: Modes of operation, type: I8, access: rww, pdo: true, default: 1}
  0x6061:0: {name: Modes of operation display, type: I8, access: ro, pdo: true, value: 1}
  0x6064:0: {name: Position actual value, type: I32, access: ro, pdo: true, value: 3200}
  0x6065:0: {name: Following error window, type: U32, access: rww, pdo: true, default: 2000, value: 20000}
  0x606C:0: {name: Velocity actual value, type: I32, access: ro, pdo: true, value: 0}
  0x607A:0: {name: Target position, type: I32, access: rww, pdo: true, default: 0}
  0x607D:1: {name: Min position limit, type: I32, access: rww, pdo: true, default: 0}
  0x607D:2: {name: Max position limit, type: I32, access: rww, pdo: true, default: 0}
  0x6081:0: {name: Profile velocity, type: U32, access: rww, pdo: true, low: 1, high: 50000, default: 1000, value: 1300}
  0x6083:0: {name: Profile acceleration, type: U32, access: rww, pdo: true, low: 1, high: 4294967295, default: 10000}
  0x6084:0: {name: Profile deceleration, type: U32, access: rww, pdo: true, low: 1, high: 4294967295, default: 10000}
  0x6085:0: {name: Quick stop deceleration, type: U32, access: rww, pdo: true, low: 1, high: 4294967295, default: 10000}
  0x60A9:0: {name: SI unit velocity, type: U32, access: rw, pdo: false, default: 11814656}
  0x60C2:1: {name: Interpolation time period value, type: U8, access: rww, pdo: true, low: 0, high: 100, default: 0}
  0x60C2:2: {name: Interpolation time index, type: I8, access: rww, pdo: true, default: -3}
  0x6502:0: {name: Supported drive modes, type: U32, access: ro, pdo: true, value: 933}
