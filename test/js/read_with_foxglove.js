// Read MCAP files as Foxglove Studio does: @mcap/core's indexed reader (summary, indexes,
// footer) with @mcap/support's decompressors, each ros2msg schema parsed by @foxglove/rosmsg
// (parse(text, {ros2: true})) and each CDR message decoded by @foxglove/rosmsg2-serialization.
//
//   node read_with_foxglove.js FILE.mcap ...   (the packages on NODE_PATH)
//
// Prints one JSON line per message: {file, topic, schema, sequence, log_time, message}; int64
// and uint64 values as strings. Exits 1 with the library's error on stderr at the first failure.
"use strict";
const fs = require("fs");
const { McapIndexedReader } = require("@mcap/core");
const { loadDecompressHandlers } = require("@mcap/support");
const { parse } = require("@foxglove/rosmsg");
const { MessageReader } = require("@foxglove/rosmsg2-serialization");

function bufferReadable(buffer) {
  return {
    size: async () => BigInt(buffer.length),
    read: async (offset, size) => buffer.subarray(Number(offset), Number(offset + size)),
  };
}

const plain = (_key, value) => (typeof value === "bigint" ? value.toString() : value instanceof Float64Array ? Array.from(value) : value);

async function main(files) {
  const decompressHandlers = await loadDecompressHandlers();
  for (const file of files) {
    const reader = await McapIndexedReader.Initialize({ readable: bufferReadable(fs.readFileSync(file)), decompressHandlers });
    const readers = new Map();
    for (const [id, channel] of reader.channelsById) {
      const schema = reader.schemasById.get(channel.schemaId);
      if (schema.encoding !== "ros2msg" || channel.messageEncoding !== "cdr") {
        throw new Error(`${file}: ${channel.topic}: schema ${schema.encoding} / messages ${channel.messageEncoding}`);
      }
      const text = new TextDecoder().decode(schema.data);
      readers.set(id, [schema.name, new MessageReader(parse(text, { ros2: true }))]);
    }
    for await (const message of reader.readMessages()) {
      const [schema, decoder] = readers.get(message.channelId);
      const decoded = decoder.readMessage(message.data);
      const topic = reader.channelsById.get(message.channelId).topic;
      process.stdout.write(JSON.stringify({ file, topic, schema, sequence: message.sequence, log_time: message.logTime, message: decoded }, plain) + "\n");
    }
  }
}

main(process.argv.slice(2)).catch((error) => {
  process.stderr.write(`${error.stack || error}\n`);
  process.exit(1);
});
