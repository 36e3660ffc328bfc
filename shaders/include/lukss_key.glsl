// LU-KSS's order on uncertainty values as unsigned ints: key(a) < key(b) iff a < b for numbers,
// -0 and +0 share a key, and every NaN gets the largest key (it sorts above +inf). Bit
// operations only, so no compiler assumption about NaN or float compares can change it.
#ifndef COGSTEREO_LUKSS_KEY_GLSL
#define COGSTEREO_LUKSS_KEY_GLSL

const uint LUKSS_NAN_KEY = 0xFFFFFFFFu;

uint lukssKey(float f) {
  uint b = floatBitsToUint(f);
  if ((b & 0x7FFFFFFFu) > 0x7F800000u) return LUKSS_NAN_KEY;
  if ((b & 0x7FFFFFFFu) == 0u) b = 0u;
  return (b & 0x80000000u) != 0u ? ~b : (b | 0x80000000u);
}

float lukssValue(uint key) { return uintBitsToFloat((key & 0x80000000u) != 0u ? key & 0x7FFFFFFFu : ~key); }

// Anchors are U <= the selected order statistic; when that is NaN, nothing is <= it.
bool lukssIsAnchor(uint key, uint thresholdKey) { return thresholdKey != LUKSS_NAN_KEY && key <= thresholdKey; }

#endif
