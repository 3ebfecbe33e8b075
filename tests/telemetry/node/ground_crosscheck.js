#!/usr/bin/env node
// The node-mavlink cross-check of the ground station's side of libs/telemetry (ground.h, used by
// quad-link; ctest: link.crosscheck_node_mavlink).
//
//   node ground_crosscheck.js GROUND_CROSSCHECK_BINARY WORK_DIR
//
// 1. The ground-only message table (ids, lengths, CRC_EXTRA) equals mavlink-mappings'.
// 2. What a ground station sends (PARAM_REQUEST_LIST, PARAM_REQUEST_READ, PARAM_SET,
//    COMMAND_LONG, MISSION_CLEAR_ALL, a GCS HEARTBEAT; MAVLink 2 and 1), as our encoder writes it,
//    is split and CRC-checked by node-mavlink, every field equals what we encoded, and
//    node-mavlink re-serialising it gives the same MAVLink 2 bytes.
// 3. What a craft sends, written by node-mavlink (MAVLink 2 and 1), goes through GroundParser:
//    every field of every message ground.h decodes must match; a message of the ground-only table
//    is checked but not decoded, one of neither table handed out unchecked, a corrupted one dropped.
// Exit 0: all matched; 1: a mismatch (each printed); 77: node-mavlink is not installed (skip).
'use strict';
const fs = require('fs');
const path = require('path');
const { mav, expect, same, runner, checkTable, checkEncoded, message, finish } = require('./mav_check');

const { MavLinkProtocolV1, MavLinkProtocolV2 } = mav;

const [binary, workDir] = process.argv.slice(2);
if (!binary || !workDir) {
  console.error('usage: ground_crosscheck.js GROUND_CROSSCHECK_BINARY WORK_DIR');
  process.exit(2);
}
fs.mkdirSync(workDir, { recursive: true });
const run = runner(binary);

async function checkOurParser() {
  // [version, message, how]; how: undefined decoded, 'checked' checked only, 'unchecked', 'corrupt'.
  const cases = [
    [2, message('HEARTBEAT', { type: 2, autopilot: 0, baseMode: 209, customMode: 4, systemStatus: 4, mavlinkVersion: 3 })],
    [1, message('HEARTBEAT', { type: 2, autopilot: 0, baseMode: 81, customMode: 1, systemStatus: 3, mavlinkVersion: 3 })],
    [2, message('SYS_STATUS', { onboardControlSensorsPresent: 0x0221802F, onboardControlSensorsEnabled: 0x0221802D,
                                onboardControlSensorsHealth: 0x0021802F, load: 619, voltageBattery: 15920,
                                currentBattery: -1, batteryRemaining: -1, dropRateComm: 25, errorsComm: 3,
                                errorsCount1: 1, errorsCount2: 2, errorsCount3: 3, errorsCount4: 65535 })],
    [2, message('ATTITUDE', { timeBootMs: 4000000001, roll: 0.1, pitch: -0.25, yaw: 3.1415927,
                              rollspeed: -1.5e-3, pitchspeed: 2.75, yawspeed: -6.5 })],
    [1, message('ATTITUDE', { timeBootMs: 12, roll: -1, pitch: 0, yaw: 0.5, rollspeed: 0, pitchspeed: 0, yawspeed: 1 })],
    [2, message('GPS_RAW_INT', { timeUsec: 1234567890123n, lat: 473977419, lon: -1225319770, alt: 488123, eph: 120,
                                 epv: 210, vel: 1534, cog: 35999, fixType: 3, satellitesVisible: 11,
                                 altEllipsoid: 535000, hAcc: 1800, vAcc: 2500, velAcc: 300, hdgAcc: 45000, yaw: 17999 })],
    [2, message('GLOBAL_POSITION_INT', { timeBootMs: 123456, lat: -338688000, lon: 1512093000, alt: -12000,
                                         relativeAlt: 35400, vx: -321, vy: 1200, vz: -45, hdg: 27099 })],
    [2, message('PARAM_VALUE', { paramId: 'RATE_ROLL_KP', paramValue: 0.0875, paramType: 9, paramCount: 42, paramIndex: 7 })],
    [2, message('PARAM_VALUE', { paramId: 'ABCDEFGHIJKLMNOP', paramValue: -3.5, paramType: 9, paramCount: 42, paramIndex: 65535 })],
    [2, message('COMMAND_ACK', { command: 400, result: 2, progress: 0, resultParam2: -7, targetSystem: 255, targetComponent: 190 })],
    [1, message('COMMAND_ACK', { command: 400, result: 0, progress: 0, resultParam2: 0, targetSystem: 0, targetComponent: 0 })],
    [2, message('STATUSTEXT', { severity: 4, text: 'PREARM: gyro-uncalibrated', id: 0, chunkSeq: 0 })],
    [2, message('STATUSTEXT', { severity: 2, text: 'x'.repeat(50), id: 513, chunkSeq: 2 })],
    [2, message('MISSION_CURRENT', { seq: 2, total: 3, missionState: 3, missionMode: 1, missionId: 0xDEADBEEF,
                                     fenceId: 0, rallyPointsId: 5 })],
    [2, message('MISSION_ITEM_REACHED', { seq: 2 })],
    [2, message('MISSION_REQUEST_INT', { seq: 513, targetSystem: 255, targetComponent: 190, missionType: 0 })],
    [2, message('MISSION_REQUEST', { seq: 7, targetSystem: 255, targetComponent: 190, missionType: 0 })],
    [2, message('MISSION_ACK', { targetSystem: 255, targetComponent: 190, type: 13, missionType: 0, opaqueId: 0 })],
    [2, message('SYSTEM_TIME', { timeUnixUsec: 1700000000000000n, timeBootMs: 5 }), 'checked'],
    [2, message('VFR_HUD', { airspeed: 1, groundspeed: 2, heading: 3, throttle: 4, alt: 5, climb: 6 }), 'unchecked'],
    [2, message('ATTITUDE', { timeBootMs: 1, roll: 1, pitch: 1, yaw: 1, rollspeed: 1, pitchspeed: 1, yawspeed: 1 }), 'corrupt'],
    [2, message('MISSION_ITEM_REACHED', { seq: 9 })],
  ];
  const chunks = [Buffer.from([0x00, 0x55, 0xAA])];
  const expected = [];
  cases.forEach(([version, m, how], i) => {
    const seq = (i * 37) & 0xFF;
    const proto = version === 2 ? new MavLinkProtocolV2(1, 1) : new MavLinkProtocolV1(1, 1);
    const frame = proto.serialize(m, seq);
    if (how === 'corrupt') frame[frame.length - 5] ^= 0x40;
    chunks.push(frame);
    if (how !== 'corrupt') expected.push({ version, seq, m, how });
  });
  const file = path.join(workDir, 'ground_theirs.bin');
  fs.writeFileSync(file, Buffer.concat(chunks));
  const result = run('read', file);
  expect(result.frames.length === expected.length, `GroundParser handed out ${result.frames.length} frames, node-mavlink sent ${expected.length} whole ones`);
  let skipped = 0;
  for (let i = 0; i < Math.min(result.frames.length, expected.length); ++i) {
    const got = result.frames[i], want = expected[i], clazz = want.m.constructor;
    const where = `frame ${i} (${clazz.MSG_NAME} v${want.version})`;
    expect(got.msgid === clazz.MSG_ID && got.version === want.version && got.seq === want.seq && got.sysid === 1 &&
           got.compid === 1, `${where}: header ${JSON.stringify(got)}`);
    expect(got.checked === (want.how !== 'unchecked'), `${where}: checked ${got.checked}`);
    if (want.how) {
      expect(got.fields === null, `${where}: decoded, but ground.h has no decoder for it`);
      continue;
    }
    expect(got.fields !== null, `${where}: not decoded`);
    if (!got.fields) continue;
    for (const f of clazz.FIELDS) {
      if (!(f.source in got.fields) && f.extension) {
        ++skipped;  // an extension ground.h does not read (SYS_STATUS's extended sensor bits)
        continue;
      }
      let w = want.m[f.name];
      if (want.version === 1 && f.extension) w = typeof w === 'bigint' ? 0n : (f.type.startsWith('char') ? '' : 0);
      if (f.type === 'float') w = Math.fround(w);
      if (f.type.startsWith('char')) w = String(w).slice(0, f.length);
      expect(f.source in got.fields, `${where}: our decoder gives no ${f.source}`);
      expect(same(got.fields[f.source], w), `${where}: ${f.source} = ${got.fields[f.source]}, node-mavlink sent ${w}`);
    }
  }
  const st = result.stats;
  expect(st.bad_crc === 1, `bad_crc ${st.bad_crc} != 1`);
  expect(st.unchecked === 1, `unchecked ${st.unchecked} != 1`);
  expect(st.noise_bytes >= 3, `noise_bytes ${st.noise_bytes} < 3`);
  console.log(`node-mavlink -> GroundParser: ${result.frames.length} frames, ${skipped} extension fields not read, stats ${JSON.stringify(st)}`);
}

finish(async () => {
  const table = run('table');
  expect(table.length >= 5, `ground-only table has ${table.length} entries`);
  checkTable(table);
  console.log(`ground-only table: ${table.length} messages`);
  const file = path.join(workDir, 'ground_ours.bin');
  const sent = run('write', file);
  const n = await checkEncoded(sent, fs.readFileSync(file));
  console.log(`our ground encoder -> node-mavlink: ${n} frames decoded`);
  await checkOurParser();
}, 'ground_crosscheck.js');
