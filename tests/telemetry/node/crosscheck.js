#!/usr/bin/env node
// The node-mavlink cross-check of libs/telemetry (ctest: telemetry.crosscheck_node_mavlink).
//
//   node crosscheck.js TELEMETRY_CROSSCHECK_BINARY WORK_DIR
//
// 1. Our message table (ids, MAVLink 1 and 2 lengths, CRC_EXTRA) equals mavlink-mappings'.
// 2. Frames our encoder wrote are split and CRC-checked by node-mavlink, every field it decodes
//    equals what our encoder was given, and node-mavlink serialising the decoded message again
//    gives byte for byte the same MAVLink 2 frame (truncation and CRC included).
// 3. Frames node-mavlink writes (MAVLink 2 and 1, a signed one, an unknown message, a corrupted
//    one) are parsed by ours: every field of every message we receive must match, the others be
//    dropped and counted.
// Exit 0: all matched; 1: a mismatch (each printed); 77: node-mavlink is not installed (skip).
'use strict';
const fs = require('fs');
const path = require('path');
const { mav, expect, same, runner, checkTable, checkEncoded, message, finish } = require('./mav_check');

const { MavLinkProtocolV1, MavLinkProtocolV2, MavLinkPacketSignature } = mav;

const [binary, workDir] = process.argv.slice(2);
if (!binary || !workDir) {
  console.error('usage: crosscheck.js TELEMETRY_CROSSCHECK_BINARY WORK_DIR');
  process.exit(2);
}
fs.mkdirSync(workDir, { recursive: true });
const run = runner(binary);

async function checkOurEncoder() {
  const file = path.join(workDir, 'ours.bin');
  const sent = run('write', file);
  const n = await checkEncoded(sent, fs.readFileSync(file));
  console.log(`our encoder -> node-mavlink: ${n} frames decoded`);
}

async function checkOurParser() {
  // What node-mavlink sends, and what our parser must make of it (null: dropped).
  const cases = [
    [2, message('PARAM_REQUEST_LIST', { targetSystem: 1, targetComponent: 1 })],
    [2, message('PARAM_REQUEST_READ', { targetSystem: 1, targetComponent: 0, paramId: 'RATE_ROLL_KP', paramIndex: -1 })],
    [2, message('PARAM_REQUEST_READ', { targetSystem: 1, targetComponent: 1, paramId: '', paramIndex: 513 })],
    [2, message('PARAM_SET', { targetSystem: 1, targetComponent: 1, paramId: 'ABCDEFGHIJKLMNOP', paramValue: 0.0875, paramType: 9 })],
    [2, message('PARAM_SET', { targetSystem: 1, targetComponent: 1, paramId: 'X', paramValue: 0, paramType: 0 })],
    [2, message('COMMAND_LONG', { targetSystem: 1, targetComponent: 1, command: 400, confirmation: 0,
                                  _param1: 1, _param2: 21196, _param3: -0.5, _param4: 1e-3,
                                  _param5: 123456.75, _param6: -7, _param7: 3.25 })],
    [2, message('HEARTBEAT', { type: 6, autopilot: 8, baseMode: 192, customMode: 0, systemStatus: 4, mavlinkVersion: 3 })],
    [1, message('HEARTBEAT', { type: 6, autopilot: 8, baseMode: 0, customMode: 0xDEADBEEF, systemStatus: 4, mavlinkVersion: 3 })],
    [1, message('PARAM_SET', { targetSystem: 1, targetComponent: 1, paramId: 'YAW_KP', paramValue: -3.5, paramType: 9 })],
    [1, message('COMMAND_LONG', { targetSystem: 1, targetComponent: 1, command: 400, confirmation: 2,
                                  _param1: 0, _param2: 0, _param3: 0, _param4: 0, _param5: 0, _param6: 0, _param7: 0 })],
    [2, message('MISSION_COUNT', { targetSystem: 1, targetComponent: 1, count: 3, missionType: 0, opaqueId: 0 })],
    [1, message('MISSION_COUNT', { targetSystem: 1, targetComponent: 1, count: 65535, missionType: 0, opaqueId: 0 })],
    [2, message('MISSION_ITEM_INT', { targetSystem: 1, targetComponent: 1, seq: 2, frame: 6, command: 16,
                                      current: 0, autocontinue: 1, param1: 0.5, param2: 2, param3: 0,
                                      param4: -1.25, x: -338688000, y: 1512093000, z: 25.5, missionType: 0 })],
    [1, message('MISSION_ITEM_INT', { targetSystem: 1, targetComponent: 1, seq: 0, frame: 3, command: 16,
                                      current: 1, autocontinue: 1, param1: 0, param2: 0, param3: 0,
                                      param4: 0, x: 473977419, y: -1225319770, z: 10, missionType: 0 })],
    [2, message('MISSION_REQUEST_INT', { targetSystem: 1, targetComponent: 1, seq: 1, missionType: 0 })],
    [2, message('MISSION_ACK', { targetSystem: 1, targetComponent: 1, type: 0, missionType: 0, opaqueId: 0 })],
    [2, message('MISSION_ACK', { targetSystem: 1, targetComponent: 1, type: 13, missionType: 2, opaqueId: 0xDEADBEEF })],
    [2, message('MISSION_REQUEST_LIST', { targetSystem: 1, targetComponent: 1, missionType: 0 })],
    [2, message('MISSION_CLEAR_ALL', { targetSystem: 1, targetComponent: 1, missionType: 1 })],
    [2, message('SYSTEM_TIME', { timeUnixUsec: 1700000000000000n, timeBootMs: 5 }), 'unknown'],
    [2, message('PARAM_SET', { targetSystem: 1, targetComponent: 1, paramId: 'SIGNED', paramValue: 1, paramType: 9 }), 'signed'],
    [2, message('PARAM_SET', { targetSystem: 1, targetComponent: 1, paramId: 'CORRUPT', paramValue: 1, paramType: 9 }), 'corrupt'],
    [2, message('PARAM_REQUEST_LIST', { targetSystem: 1, targetComponent: 1 })],
  ];
  const chunks = [Buffer.from([0x00, 0x55, 0xAA])];  // line noise first
  const expected = [];
  cases.forEach(([version, m, how], i) => {
    const seq = (i * 37) & 0xFF;
    let frame;
    if (how === 'signed') {
      const proto = new MavLinkProtocolV2(255, 190, 0x01);
      frame = proto.sign(proto.serialize(m, seq), 1, MavLinkPacketSignature.key('test key'));
    } else {
      const proto = version === 2 ? new MavLinkProtocolV2(255, 190) : new MavLinkProtocolV1(255, 190);
      frame = proto.serialize(m, seq);
    }
    if (how === 'corrupt') frame[frame.length - 5] ^= 0x40;
    chunks.push(frame);
    if (!how) expected.push({ version, seq, m });
  });
  const file = path.join(workDir, 'theirs.bin');
  fs.writeFileSync(file, Buffer.concat(chunks));
  const result = run('read', file);
  expect(result.frames.length === expected.length, `our parser decoded ${result.frames.length} frames, node-mavlink sent ${expected.length} good ones`);
  for (let i = 0; i < Math.min(result.frames.length, expected.length); ++i) {
    const got = result.frames[i], want = expected[i];
    const clazz = want.m.constructor;
    const where = `frame ${i} (${clazz.MSG_NAME} v${want.version})`;
    expect(got.name === clazz.MSG_NAME, `${where}: decoded as ${got.name}`);
    expect(got.msgid === clazz.MSG_ID && got.version === want.version && got.seq === want.seq &&
           got.sysid === 255 && got.compid === 190, `${where}: header ${JSON.stringify(got)}`);
    if (!got.fields) continue;
    for (const f of clazz.FIELDS) {
      const key = f.source;
      let w = want.m[f.name];
      if (f.type === 'float') w = Math.fround(w);
      if (f.type.startsWith('char')) w = String(w).slice(0, f.length);
      expect(key in got.fields, `${where}: our decoder gives no ${key}`);
      expect(same(got.fields[key], w), `${where}: ${key} = ${got.fields[key]}, node-mavlink sent ${w}`);
    }
  }
  const st = result.stats;
  expect(st.unknown_id === 1, `unknown_id ${st.unknown_id} != 1`);
  expect(st.signed_frames === 1, `signed_frames ${st.signed_frames} != 1`);
  expect(st.bad_crc === 1, `bad_crc ${st.bad_crc} != 1`);
  expect(st.noise_bytes >= 3, `noise_bytes ${st.noise_bytes} < 3`);
  console.log(`node-mavlink -> our parser: ${result.frames.length} frames decoded, stats ${JSON.stringify(st)}`);
}

finish(async () => {
  checkTable(run('table'));
  await checkOurEncoder();
  await checkOurParser();
}, 'crosscheck.js');
