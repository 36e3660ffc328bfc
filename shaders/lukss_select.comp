#version 450
// One pass of LU-KSS's radix select, one invocation: the bin of lukss_histogram's counts (summed
// over the chunks in order) that holds the wanted rank among the keys matching the prefix.
// It appends the bin to the prefix and keeps the rank left within it. After the 8th pass,
// state[0] is the key of the order statistic at rank p.rank.
layout(local_size_x = 1) in;

layout(binding = 0) readonly buffer Hist { uint hist[]; };
layout(binding = 1) buffer State { uint state[]; };

layout(push_constant) uniform Push {
  int chunks;
  int pass;
  int shift;
  uint rank;  // the order statistic wanted (pass 0)
} p;

void main() {
  uint rank = p.pass == 0 ? p.rank : state[1];
  const uint prefix = p.pass == 0 ? 0u : state[0];
  uint bin = 15u;  // the counts always hold the rank; this default is never taken
  for (uint b = 0u; b < 16u; ++b) {
    uint count = 0u;
    for (int c = 0; c < p.chunks; ++c) count += hist[int(b) * p.chunks + c];
    if (rank < count) {
      bin = b;
      break;
    }
    rank -= count;
  }
  state[0] = prefix | (bin << uint(p.shift));
  state[1] = rank;
}
