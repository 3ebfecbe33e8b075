// mav_check.js - what the node-mavlink cross-checks share (crosscheck.js for the craft's side of
// libs/telemetry, ground_crosscheck.js for the ground station's): node-mavlink itself (exit 77,
// skipped, without it), the expectations and their count, the C++ half's JSON, the check of a
// message table against mavlink-mappings and the check of frames our encoder wrote.
'use strict';
const { execFileSync } = require('child_process');

let mav;
try {
  mav = require('node-mavlink');
} catch (e) {
  console.log('SKIP: node-mavlink is not installed in ' + __dirname +
              ' (tools/install-deps runs npm ci there)');
  process.exit(77);
}
const { minimal, common, MavLinkPacketSplitter, MavLinkPacketParser, MavLinkProtocolV2, x25crc } = mav;
const REGISTRY = { ...minimal.REGISTRY, ...common.REGISTRY };
const BY_NAME = {};
for (const id of Object.keys(REGISTRY)) BY_NAME[REGISTRY[id].MSG_NAME] = REGISTRY[id];

let failures = 0;
let checks = 0;
function expect(ok, what) {
  ++checks;
  if (!ok) {
    ++failures;
    console.log('MISMATCH: ' + what);
  }
}
function same(a, b) {
  if (typeof a === 'bigint' || typeof b === 'bigint') return BigInt(a) === BigInt(b);
  return a === b;
}

function parseFrames(bytes) {
  return new Promise((resolve, reject) => {
    const splitter = new MavLinkPacketSplitter();
    const parser = new MavLinkPacketParser();
    const packets = [];
    splitter.pipe(parser);
    parser.on('data', p => packets.push(p));
    parser.on('end', () => resolve({ packets, invalid: splitter.invalidPackages,
                                     unknown: splitter.unknownPackagesCount }));
    parser.on('error', reject);
    splitter.end(bytes);
  });
}

// The C++ half: `binary ARGS...` prints JSON.
const runner = binary => (...args) => JSON.parse(execFileSync(binary, args, { encoding: 'utf8' }));

function baseLength(clazz) {
  return clazz.FIELDS.filter(f => !f.extension)
    .reduce((n, f) => n + (f.length ? f.length * f.size : f.size), 0);
}

// Each entry {id, base_length, full_length, crc_extra} equals mavlink-mappings'.
function checkTable(table) {
  for (const e of table) {
    const clazz = REGISTRY[e.id];
    expect(!!clazz, `table id ${e.id} unknown to mavlink-mappings`);
    if (!clazz) continue;
    const n = clazz.MSG_NAME;
    expect(e.crc_extra === clazz.MAGIC_NUMBER, `${n} CRC_EXTRA ${e.crc_extra} != ${clazz.MAGIC_NUMBER}`);
    expect(e.full_length === clazz.PAYLOAD_LENGTH, `${n} length ${e.full_length} != ${clazz.PAYLOAD_LENGTH}`);
    expect(e.base_length === baseLength(clazz), `${n} MAVLink 1 length ${e.base_length} != ${baseLength(clazz)}`);
  }
}

// Frames our encoder wrote (`bytes`; `sent`: what each was given, from the C++ half's `write`)
// are split and CRC-checked by node-mavlink, every field it decodes equals what our encoder was
// given, and node-mavlink serialising the decoded message again gives byte for byte the same
// MAVLink 2 frame (truncation and CRC included). Returns the number of frames decoded.
async function checkEncoded(sent, bytes) {
  const { packets, invalid, unknown } = await parseFrames(bytes);
  expect(invalid === 0, `node-mavlink rejected ${invalid} of our frames (CRC)`);
  expect(unknown === 0, `node-mavlink did not know ${unknown} of our frames`);
  expect(packets.length === sent.length, `node-mavlink found ${packets.length} frames, we wrote ${sent.length}`);
  const total = sent.reduce((n, s) => n + s.length, 0);
  expect(total === bytes.length, `frame lengths add up to ${total}, file has ${bytes.length}`);
  for (let i = 0; i < Math.min(packets.length, sent.length); ++i) {
    const p = packets[i], s = sent[i];
    const where = `frame ${i} (${s.name} v${s.version})`;
    const clazz = BY_NAME[s.name];
    expect(p.header.msgid === clazz.MSG_ID, `${where}: msgid ${p.header.msgid}`);
    expect(p.protocol.constructor.NAME === (s.version === 2 ? 'MAV_V2' : 'MAV_V1'), `${where}: protocol ${p.protocol.constructor.NAME}`);
    expect(p.header.seq === s.seq, `${where}: seq ${p.header.seq} != ${s.seq}`);
    expect(p.header.sysid === s.sysid && p.header.compid === s.compid, `${where}: ids`);
    expect(p.buffer.length === s.length, `${where}: frame length ${p.buffer.length} != ${s.length}`);
    // The CRC again, from the raw bytes, with mavlink-mappings' CRC_EXTRA.
    const crc = x25crc(p.buffer, 1, 2, clazz.MAGIC_NUMBER);
    expect(crc === p.buffer.readUInt16LE(p.buffer.length - 2), `${where}: CRC`);
    const data = p.protocol.data(p.payload, clazz);
    for (const f of clazz.FIELDS) {
      if (s.version === 1 && f.extension) continue;  // not carried by MAVLink 1
      expect(f.source in s.fields, `${where}: our test gives no value for ${f.source}`);
      const want = s.fields[f.source];
      const got = data[f.name];
      expect(same(got, want), `${where}: ${f.source} = ${got}, we encoded ${want}`);
    }
    if (s.version === 2) {
      const again = new MavLinkProtocolV2(s.sysid, s.compid).serialize(data, s.seq);
      expect(Buffer.compare(again, p.buffer) === 0,
             `${where}: node-mavlink writes ${again.toString('hex')}, we wrote ${p.buffer.toString('hex')}`);
    }
  }
  return packets.length;
}

function message(name, values) {
  const m = new BY_NAME[name]();
  Object.assign(m, values);
  return m;
}

// Runs the checks, prints the count, exits 0 when all matched, 1 otherwise.
function finish(checksFn, name) {
  checksFn().then(() => {
    console.log(`${checks - failures} passed, ${failures} failed`);
    process.exit(failures === 0 ? 0 : 1);
  }).catch(e => {
    console.log(name + ': ' + e.stack);
    process.exit(1);
  });
}

module.exports = { mav, REGISTRY, BY_NAME, expect, same, parseFrames, runner, baseLength, checkTable,
                   checkEncoded, message, finish };
