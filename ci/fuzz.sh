#!/usr/bin/env bash
# ci/fuzz.sh — builds the libFuzzer harnesses tests/fuzz/fuzz_*.cpp (clang++, ASan + UBSan) and runs each for FUZZ_SECONDS on a seed corpus it generates.
# Everything goes to FUZZ_DIR (default /tmp/fuzz): obj/ and bin/ (the build), corpus/TARGET/ (the
# generated seeds plus what the fuzzer keeps; reused by the next run), artifacts/TARGET/ (inputs
# that failed), logs/TARGET.log. FUZZ_TARGETS picks harnesses (default: all), FUZZ_SECONDS the run
# time of each (default 60; 0 = build only), FUZZ_JOBS how many run at once (default 1),
# FUZZ_BOARD the board profile that sizes the buffers (default host-sim).
# Exit status: 0 nothing found, 1 a fuzzer found a crash, leak, timeout or out-of-memory (the
# input is in artifacts/TARGET/; rerun it with bin/fuzz_TARGET FILE), 2 a build failure.
set -uo pipefail
cd "$(dirname "$0")/.."
ROOT=$(pwd)
OUT=${FUZZ_DIR:-/tmp/fuzz}
SECS=${FUZZ_SECONDS:-60}
PAR=${FUZZ_JOBS:-1}
BOARD=${FUZZ_BOARD:-host-sim}
JOBS=$(nproc 2>/dev/null || echo 2)
CCACHE=$(command -v ccache || true)  # as the CMake build does
ALL_TARGETS=(console register_map modbus_rtu modbus_tcp image_io config scenario replay decode calibration)
read -r -a TARGETS <<< "${FUZZ_TARGETS:-${ALL_TARGETS[*]}}"
mkdir -p "$OUT"/{obj,bin,corpus,artifacts,logs,dict}

# ---- clang with the libFuzzer runtime --------------------------------------------------------
probe_clang() {
  printf 'extern "C" int LLVMFuzzerTestOneInput(const unsigned char*, unsigned long) { return 0; }\n' >"$OUT/probe.cpp"
  command -v clang++ >/dev/null && clang++ -fsanitize=fuzzer,address,undefined "$OUT/probe.cpp" -o "$OUT/probe" 2>/dev/null
}
if ! probe_clang; then
  SUDO=""
  [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  export DEBIAN_FRONTEND=noninteractive
  echo "fuzz: installing clang and its libFuzzer runtime"
  $SUDO apt-get update -qq || true
  $SUDO apt-get install -y -qq --no-install-recommends clang >/dev/null || { echo "fuzz: FAIL (apt-get install clang)"; exit 2; }
  major=$(clang++ -dumpversion | cut -d. -f1)
  $SUDO apt-get install -y -qq --no-install-recommends "libclang-rt-$major-dev" >/dev/null 2>&1 || true
  probe_clang || { echo "fuzz: FAIL (clang++ -fsanitize=fuzzer does not link)"; exit 2; }
fi

# ---- build -----------------------------------------------------------------------------------
# The CMake build's include paths (app/, drivers/, hal/include, firmware/include, the board's
# include/, Eigen, the pkg-config libraries, OpenCV) and warnings (clang ignores the firmware's
# `#pragma GCC optimize`); the firmware keeps -fno-exceptions.
CXXFLAGS=(-std=c++20 -O1 -g -fno-omit-frame-pointer -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
          -Wall -Wextra -Wno-missing-field-initializers -Wno-unknown-pragmas
          -I"$ROOT/app" -I"$ROOT/drivers" -I"$ROOT/hal/include" -I"$ROOT/firmware/include" -I"$ROOT/board/$BOARD/include"
          -isystem /usr/include/eigen3 -isystem /usr/include/opencv4)
read -r -a PKG_CFLAGS <<< "$(pkg-config --cflags libmodbus libpng libgpiod libdc1394-2 libusb-1.0 2>/dev/null)"
CXXFLAGS+=("${PKG_CFLAGS[@]}")
FW_FLAGS=(-fno-exceptions)
LIBS_ALL=(-lmodbus -lgpiod -ldc1394 -lusb-1.0 -lpng16 -lopencv_imgproc -lopencv_core -lutil -pthread)

# Sources each harness needs besides itself (the whole appliance only where the code under test needs one).
everything() {
  ls firmware/src/*.cpp
  find drivers -name '*.cpp' | sort
  find app -name '*.cpp' ! -name main.cpp ! -path 'app/commands/*' | sort
}
sources_of() {
  case "$1" in
    console | config) everything ;;
    register_map) echo app/io/register_map.cpp ;;
    modbus_rtu | modbus_tcp) echo app/io/modbus_server.cpp app/io/register_map.cpp ;;
    calibration) echo drivers/rectify/rectify.cpp ;;
    image_io) echo drivers/imageio/image_io.cpp ;;
    scenario) ls drivers/sim/*.cpp ;;
    replay | decode) echo drivers/decode/decode.cpp drivers/imageio/image_io.cpp; ls drivers/replay/*.cpp ;;
  esac
}
libs_of() {
  case "$1" in
    console | config) echo "${LIBS_ALL[@]}" ;;
    register_map | scenario) echo "" ;;
    modbus_rtu) echo -lmodbus -lutil -pthread ;;
    modbus_tcp) echo -lmodbus -pthread ;;
    calibration) echo -lopencv_core ;;
    image_io | replay | decode) echo -lpng16 ;;
  esac
}
obj_of() { echo "$OUT/obj/$(echo "$1" | tr / _).o"; }

# compile SRC: one object (ccache makes the unchanged ones free).
compile() {
  local src=$1 flags=()
  case "$src" in firmware/*) flags=("${FW_FLAGS[@]}") ;; esac
  case "$src" in tests/fuzz/*) flags=(-DHC_SOURCE_DIR="\"$ROOT\"") ;; esac
  $CCACHE clang++ "${CXXFLAGS[@]}" "${flags[@]}" -c "$src" -o "$(obj_of "$src")" 2>"$(obj_of "$src").log" ||
    { echo "fuzz: FAIL: compiling $src:"; head -30 "$(obj_of "$src").log"; return 1; }
}

srcs=()
for t in "${TARGETS[@]}"; do
  [ -f "tests/fuzz/fuzz_$t.cpp" ] || { echo "fuzz: no harness tests/fuzz/fuzz_$t.cpp"; exit 2; }
  srcs+=("tests/fuzz/fuzz_$t.cpp")
  read -r -a s <<< "$(sources_of "$t" | tr '\n' ' ')"
  srcs+=("${s[@]}")
done
read -r -a srcs <<< "$(printf '%s\n' "${srcs[@]}" | sort -u | tr '\n' ' ')"
echo "fuzz: compiling ${#srcs[@]} sources into $OUT/obj ($JOBS at a time)"
pids=()
rc=0
for src in "${srcs[@]}"; do
  compile "$src" &
  pids+=($!)
  if [ ${#pids[@]} -ge "$JOBS" ]; then wait "${pids[0]}" || rc=1; pids=("${pids[@]:1}"); fi
done
for p in "${pids[@]}"; do wait "$p" || rc=1; done
[ $rc -eq 0 ] || exit 2
for t in "${TARGETS[@]}"; do
  objs=()
  for src in $(sources_of "$t"); do objs+=("$(obj_of "$src")"); done
  rm -f "$OUT/obj/lib_$t.a"
  ar rcs "$OUT/obj/lib_$t.a" "${objs[@]}"  # an archive: the linker takes only the objects the harness needs
  read -r -a libs <<< "$(libs_of "$t")"
  clang++ "${CXXFLAGS[@]}" "$(obj_of "tests/fuzz/fuzz_$t.cpp")" "$OUT/obj/lib_$t.a" "${libs[@]}" -o "$OUT/bin/fuzz_$t" \
    2>"$OUT/logs/link_$t.log" || { echo "fuzz: FAIL: linking fuzz_$t:"; head -30 "$OUT/logs/link_$t.log"; exit 2; }
done

# ---- seed corpora and dictionaries -----------------------------------------------------------
seed() { mkdir -p "$OUT/corpus/$1"; printf '%b' "$3" >"$OUT/corpus/$1/seed_$2"; }
# Console: option byte (bit 0 PIN 2468, bit 1 echo, bit 2 no storage), then what a technician types.
seed console help '\x01help\n'
seed console status '\x01status\ncounts\ntracks\nlog\n'
seed console pin '\x01config set gpio.pulse_ms 150\n2468\nconfig set gpio.gap_ms 120\nconfig show\nconfig save\n'
seed console wrong_pin '\x03config save\n1111\n\x03version\n'
seed console misc '\x00selftest\nversion\nbg relearn\nrestart\nfrobnicate now\nbg\nconfig\n'
seed console editing '\x02verx\x7fsion\ngarbage\x15version\nvers\x1b[Dion\n  version  \r\tversion\r\n'
seed console nopin '\x04config set gpio.pulse_ms 150\nconfig save\n'
# Configuration: the board files and site files shipped with the repository.
mkdir -p "$OUT/corpus/config" "$OUT/corpus/scenario"
for f in board/*/board.conf board/host-sim/scenarios/*.conf; do cp "$f" "$OUT/corpus/config/seed_$(echo "$f" | tr / _)"; done
seed config sections '[line.entrance]\np0_mm = 0,0,1000\np1_mm = 1000,0,1000\nin_side_mm = 500,500,1000\n[zone.hall]\nmin_mm = -1,-1,-1 # c\nmax_mm = "1,1,1"\n'
seed config set 'camera.faults = unplug:10:500,stall:20:100,garbage:5:1\nconsole.pin = "12#4"\nboard.name = ""\n'
for f in board/host-sim/scenarios/*.ini; do cp "$f" "$OUT/corpus/scenario/seed_$(basename "$f")"; done
seed scenario gains 'gain_steps = 10:0.5, 20:2\ndwell_s = 1,5\nspeed_mps = 0.5,1.5\nheight_mm = 900,2100\nbayer = RGGB\n'
python3 - "$OUT/corpus" <<'EOF' || { echo "fuzz: FAIL: seed generation"; exit 2; }
import os, struct, sys, zlib
root = sys.argv[1]
def put(t, name, data):
    os.makedirs(os.path.join(root, t), exist_ok=True)
    open(os.path.join(root, t, "seed_" + name), "wb").write(data)
def crc16(b):
    c = 0xFFFF
    for x in b:
        c ^= x
        for _ in range(8):
            c = (c >> 1) ^ 0xA001 if c & 1 else c >> 1
    return bytes([c & 0xFF, c >> 8])
def req(fc, addr, qty, extra=b""):
    return bytes([fc]) + struct.pack(">HH", addr, qty) + extra
# Register map: [options][track rows] then [length][time step] PDU ...
def rm(opt, rows, pdus):
    return bytes([opt, rows]) + b"".join(bytes([len(p), dt]) + p for dt, p in pdus)
put("register_map", "reads", rm(1, 3, [(0, req(4, 0, 31)), (0, req(4, 100, 32)), (0, req(4, 300, 125)), (0, req(3, 0, 4)),
                                       (0, req(1, 0, 3)), (0, req(2, 0, 16)), (0, req(4, 490, 2)), (0, req(0x2B, 0, 0))]))
put("register_map", "unlock_reset", rm(1, 0, [(0, req(6, 0, 4321)), (1, req(6, 1, 1)), (1, req(6, 2, 1)), (1, req(6, 3, 1439)),
                                              (1, req(5, 0, 0xFF00)), (1, req(5, 1, 0)), (200, req(6, 1, 2))]))
put("register_map", "fc16_fc15", rm(3, 48, [(0, req(16, 0, 2, bytes([4]) + struct.pack(">HH", 4321, 1))),
                                           (0, req(15, 0, 3, bytes([1, 5]))), (0, req(16, 2, 2, bytes([4]) + struct.pack(">HH", 1, 600))),
                                           (0, req(6, 0, 1111)), (0, req(16, 1, 1, bytes([2, 0, 2])))]))
put("register_map", "busy", rm(8, 0, [(0, req(4, 0, 1))]))
# Modbus RTU: whole frames (unit, PDU, CRC), as a master sends them.
def rtu(unit, pdu):
    f = bytes([unit]) + pdu
    return f + crc16(f)
put("modbus_rtu", "read_input", rtu(1, req(4, 0, 11)))
put("modbus_rtu", "read_holding", rtu(1, req(3, 0, 4)))
put("modbus_rtu", "unlock", rtu(1, req(6, 0, 4321)))
put("modbus_rtu", "fc16", rtu(1, req(16, 0, 2, bytes([4]) + struct.pack(">HH", 4321, 1))))
put("modbus_rtu", "coils", rtu(1, req(15, 0, 3, bytes([1, 5]))))
put("modbus_rtu", "broadcast", rtu(0, req(5, 1, 0xFF00)))
put("modbus_rtu", "other_unit", rtu(7, req(4, 0, 1)))
put("modbus_rtu", "unknown_fc", rtu(1, bytes([0x2B, 0x0E, 0x01, 0x00])))
# Modbus TCP: [flags: clients-1 (bits 0-2), half-close (3), reset (4), splits (5-7)][split lengths][payload].
def mbap(pdu, tid=1, unit=1, length=None, proto=0):
    return struct.pack(">HHHB", tid, proto, len(pdu) + 1 if length is None else length, unit) + pdu
def tcp(payload, clients=1, splits=(), half=False, reset=False):
    return bytes([(clients - 1) | (8 if half else 0) | (16 if reset else 0) | (len(splits) << 5)]) + bytes(splits) + payload
put("modbus_tcp", "read_holding", tcp(mbap(req(3, 0, 4))))
put("modbus_tcp", "read_input", tcp(mbap(req(4, 0, 31)) + mbap(req(4, 300, 125), tid=2)))
put("modbus_tcp", "read_bits", tcp(mbap(req(1, 0, 3)) + mbap(req(2, 0, 16), tid=2)))
put("modbus_tcp", "unlock_write", tcp(mbap(req(6, 0, 4321)) + mbap(req(6, 2, 1), tid=2) + mbap(req(6, 3, 1439), tid=3) +
                                      mbap(req(5, 1, 0xFF00), tid=4) + mbap(req(6, 1, 1), tid=5)))
put("modbus_tcp", "fc16_fc15", tcp(mbap(req(16, 0, 2, bytes([4]) + struct.pack(">HH", 4321, 1))) +
                                   mbap(req(15, 0, 3, bytes([1, 5])), tid=2)))
put("modbus_tcp", "split_bytewise", tcp(mbap(req(3, 0, 4)), splits=[0x81] * 7))
put("modbus_tcp", "many_clients", tcp(b"".join(mbap(req(4, 0, 1), tid=t) for t in range(8)), clients=8, splits=[12] * 7))
put("modbus_tcp", "half_close", tcp(mbap(req(4, 0, 11)), clients=2, splits=[12], half=True))
put("modbus_tcp", "reset", tcp(mbap(req(4, 0, 11)) + mbap(req(16, 0, 2, bytes([4])))[:10], reset=True))
put("modbus_tcp", "len_longer", tcp(mbap(req(3, 0, 4), length=200) + mbap(req(3, 0, 4), tid=2)))
put("modbus_tcp", "len_shorter", tcp(mbap(req(16, 0, 8, bytes([16]) + bytes(16)), length=2) + mbap(req(3, 0, 1), tid=2)))
put("modbus_tcp", "len_zero", tcp(mbap(req(3, 0, 4), length=0)))
put("modbus_tcp", "len_max", tcp(mbap(req(3, 0, 4), length=0xFFFF)))
put("modbus_tcp", "protocol_id", tcp(mbap(req(3, 0, 4), proto=0x1234)))
put("modbus_tcp", "unknown_fc", tcp(mbap(bytes([0x2B, 0x0E, 0x01, 0x00])) + mbap(bytes([0x41]) + bytes(40), tid=2)))
put("modbus_tcp", "fc16_short", tcp(mbap(req(16, 0, 100, bytes([200])) + bytes(10))))
put("modbus_tcp", "fc23_long", tcp(mbap(bytes([0x17]) + struct.pack(">HHHHB", 0, 1, 0, 1, 255) + bytes(240))))
put("modbus_tcp", "truncated", tcp(mbap(req(3, 0, 4))[:5], clients=3, splits=[3, 3]))
# Calibration: [mode: extension (bits 0-1: yml yaml xml json), two files (bit 2)] then the file(s).
K1 = [520.0, 0, 322, 0, 518, 236, 0, 0, 1]
K2 = [515.0, 0, 317, 0, 514, 243, 0, 0, 1]
D1 = [-0.2, 0.05, 0.001, -0.0008, 0, 0, 0, 0]
D2 = [-0.18, 0.04, -0.0006, 0.0005, 0.002]
R = [0.9998, -0.008, 0.0199, 0.0082, 0.9999, 0.012, -0.0198, -0.0122, 0.9997]
T = [-119.0, 1.5, -2.0]
def ymat(name, rows, cols, v, dt="d"):
    return "%s: !!opencv-matrix\n   rows: %d\n   cols: %d\n   dt: %s\n   data: [ %s ]\n" % (
        name, rows, cols, dt, ", ".join(repr(float(x)) for x in v))
def xmat(name, rows, cols, v):
    return '<%s type_id="opencv-matrix">\n  <rows>%d</rows>\n  <cols>%d</cols>\n  <dt>d</dt>\n  <data>%s</data></%s>\n' % (
        name, rows, cols, " ".join(repr(float(x)) for x in v), name)
def jmat(name, rows, cols, v):
    return '"%s": { "type_id": "opencv-matrix", "rows": %d, "cols": %d, "dt": "d", "data": [ %s ] }' % (
        name, rows, cols, ", ".join(repr(float(x)) for x in v))
def cal(mode, text):
    put("calibration", mode[0], bytes([mode[1]]) + text.encode())
yml_all = ("%YAML:1.0\n---\nimage_size: [ 640, 480 ]\n" + ymat("K1", 3, 3, K1) + ymat("D1", 1, 8, D1) + ymat("K2", 3, 3, K2) +
           ymat("D2", 1, 5, D2) + ymat("R", 3, 3, R) + ymat("T", 3, 1, T))
cal(("yml", 0), yml_all)
cal(("yml_size_keys", 1), yml_all.replace("image_size: [ 640, 480 ]", "image_width: 640\nimage_height: 480"))
cal(("yml_float", 0), yml_all.replace("dt: d", "dt: f"))
cal(("yml_nan", 0), yml_all.replace("520.0", ".nan").replace("-119.0", "-.Inf"))
cal(("yml_huge", 0), yml_all.replace("rows: 3\n   cols: 3", "rows: 100000\n   cols: 100000", 1))
cal(("yml_nested", 0), "%YAML:1.0\nK1: " + "[ " * 64 + "1" + " ]" * 64 + "\nD1: { a: { b: [ 1, 2, { c: d } ] } }\n")
intr = "%YAML:1.0\n" + ymat("M1", 3, 3, K1) + ymat("D1", 1, 5, D1[:5]) + ymat("M2", 3, 3, K2) + ymat("D2", 1, 14, D2 + [0] * 9)
extr = "%YAML:1.0\n" + ymat("R", 3, 3, R) + ymat("T", 3, 1, T) + ymat("R1", 3, 3, R) + ymat("P1", 3, 4, K1[:3] + [0] + K1[3:6] + [0] + K1[6:] + [0])
put("calibration", "two_files", bytes([4]) + struct.pack("<H", len(intr)) + intr.encode() + extr.encode())
xml = ('<?xml version="1.0"?>\n<opencv_storage>\n<image_size>640 480</image_size>\n' + xmat("K1", 3, 3, K1) + xmat("D1", 1, 8, D1) +
       xmat("K2", 3, 3, K2) + xmat("D2", 1, 5, D2) + xmat("R", 3, 3, R) + xmat("T", 3, 1, T) + "</opencv_storage>\n")
cal(("xml", 2), xml)
cal(("json", 3), "{\n" + ",\n".join(['"image_size": [ 640, 480 ]', jmat("K1", 3, 3, K1), jmat("D1", 1, 8, D1), jmat("K2", 3, 3, K2),
                                       jmat("D2", 1, 5, D2), jmat("R", 3, 3, R), jmat("T", 3, 1, T)]) + "\n}\n")
# Images: [options][w][h] then the file.
def png(w, h, color, depth, rows, extra=b"", interlace=0):
    def chunk(t, d):
        return struct.pack(">I", len(d)) + t + d + struct.pack(">I", zlib.crc32(t + d) & 0xFFFFFFFF)
    raw = b"".join(b"\x00" + r for r in rows)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, depth, color, 0, 0, interlace)) + extra +
            chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b""))
def plte(n):
    d = bytes(range(3 * n))
    return struct.pack(">I", len(d)) + b"PLTE" + d + struct.pack(">I", zlib.crc32(b"PLTE" + d) & 0xFFFFFFFF)
put("image_io", "pgm", b"\x00\x04\x03" + b"P5\n# comment\n4 3\n255\n" + bytes(range(12)))
put("image_io", "ppm", b"\x01\x02\x02" + b"P6 2 2 255\n" + bytes(range(12)))
put("image_io", "pgm16", b"\x02\x03\x02" + b"P5\n3 2\n65535\n" + bytes(range(12)))
put("image_io", "png_grey", b"\x00\x04\x04" + png(4, 4, 0, 8, [bytes([16 * y + x for x in range(4)]) for y in range(4)]))
put("image_io", "png_rgb", b"\x03\x03\x02" + png(3, 2, 2, 8, [bytes(range(9)), bytes(range(9, 18))]))
put("image_io", "png_palette", b"\x01\x04\x02" + png(4, 2, 3, 8, [bytes([0, 1, 2, 3]), bytes([3, 2, 1, 0])], plte(4)))
put("image_io", "png16", b"\x00\x02\x02" + png(2, 2, 0, 16, [bytes(range(4)), bytes(range(4, 8))]))
put("image_io", "png_rgba_interlaced", b"\x01\x05\x05" + png(5, 5, 6, 8, [bytes(range(20))] * 5, interlace=1))
put("image_io", "png_grey2", b"\x00\x08\x02" + png(8, 2, 0, 2, [b"\x1b\x55", b"\xe4\x00"]))
# Replay: mode 0 calib.ini, mode 1 truth CSV, mode 2 [u16 calib][calib][u16 left][left][right].
calib = b"# replay\nwidth = 4\nheight = 4\nfocal_px = 513.5\ncx = 1.5\ncy = 1.5\nbaseline_mm = 120\nfps = 30\n"
put("replay", "calib", b"\x00" + calib)
put("replay", "calib_bayer", b"\x00" + calib + b"bayer = RGGB\n")
put("replay", "tracks", b"\x01frame,id,x_mm,y_mm,z_mm,u,v,bbox_x,bbox_y,bbox_w,bbox_h\n0,1,10,20,3000,1.5,2.5,1,2,3,4\n")
put("replay", "events", b"\x01frame,id,line,direction\n5,1,ground,in\n6,2,gallery,out\n")
put("replay", "zones", b"\x01frame,zone,occupancy\n5,hall,3\n")
pgm = b"P5\n4 4\n255\n" + bytes(range(0, 256, 16))
ppm = b"P6\n4 4\n255\n" + bytes(range(48))
def rec(opt, c, l, r):
    return bytes([opt]) + struct.pack("<H", len(c)) + c + struct.pack("<H", len(l)) + l + r
put("replay", "frame_pgm", rec(2 | (1 << 2), calib, pgm, pgm))          # .pgm, rgb8
put("replay", "frame_ppm_grey", rec(2 | (2 << 2) | 0x20, calib, ppm, ppm))  # .ppm, gray8
put("replay", "frame_bayer", rec(2 | (1 << 2) | 0x80, calib + b"bayer = GRBG\n", pgm, pgm))  # raw mosaic, loop
g = png(4, 4, 0, 8, [bytes(range(4 * y, 4 * y + 4)) for y in range(4)])
put("replay", "frame_png", rec(2 | 0x40 | 0x80, calib, g, g))            # .png, realtime, loop
# Decoders: [decoder][width - 1][height - 1][padding][flags] then frame bytes.
frame = bytes((i * 37) & 0xFF for i in range(512))
for op, name in enumerate(["bb2", "demosaic", "yuyv", "grey_sbs", "grey_rgb", "yuyv_row", "replay_bayer"]):
    put("decode", name, bytes([op, 7, 5, 3, 0x14]) + frame)
    put("decode", name + "_grey", bytes([op, 15, 1, 0, 0x23]) + frame[:64])
EOF

# Dictionaries: the words each input language has (libFuzzer splices them in).
dict() { local t=$1; shift; printf '"%s"\n' "$@" >"$OUT/dict/$t.dict"; }
dict console help status counts tracks config show set save bg relearn selftest log version restart 2468 \
  gpio.pulse_ms board.name '\x03' '\x15' '\x1b[' '\x7f' '\x0d\x0a'
grep -ohE '\{"[a-z0-9_.*]+", KeyType' app/config/keys_*.cpp | sed -E 's/\{"(.*)", KeyType/\1/; s/\*/a/g' |
  sed 's/.*/"&"/' >"$OUT/dict/config.dict"
printf '"%s"\n' = '[' ']' '#' '\x22' true false , none unplug: stall: garbage: >>"$OUT/dict/config.dict"
grep -ohE 'key == "[a-z_]+"|field == "[a-z_]+"' drivers/sim/scenario.cpp | sed -E 's/.*"(.*)"/"\1"/' | sort -u >"$OUT/dict/scenario.dict"
printf '"%s"\n' line. zone. .from .to .in .rect left right RGGB , : nan inf 1e308 >>"$OUT/dict/scenario.dict"
dict replay width height focal_px cx cy baseline_mm fps bayer RGGB P5 P6 255 65535 frame,id,line,direction \
  frame,zone,occupancy frame,id,x_mm,y_mm,z_mm,u,v,bbox_x,bbox_y,bbox_w,bbox_h '\x89PNG\x0d\x0a\x1a\x0a' IHDR IDAT IEND
dict calibration '%YAML:1.0' '---' '!!opencv-matrix' '!!opencv-nd-matrix' rows cols sizes dt data type_id opencv-matrix \
  K1 K2 M1 M2 D1 D2 R T image_size imageSize image_width image_height '<?xml version=\x221.0\x22?>' '<opencv_storage>' \
  '</opencv_storage>' '.nan' '.inf' '1e308' '[:' '\x22' '{' '}' '[' ']' ': ' '<rows>' '<data>' '2147483647'
dict image_io P5 P6 255 65535 '\x89PNG\x0d\x0a\x1a\x0a' IHDR IDAT IEND PLTE tRNS

[ "$SECS" -gt 0 ] 2>/dev/null || { echo "fuzz: built ${TARGETS[*]} in $OUT/bin (FUZZ_SECONDS=0: not run)"; exit 0; }

# ---- run -------------------------------------------------------------------------------------
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=0}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
run() {
  local t=$1 extra=()
  [ -f "$OUT/dict/$t.dict" ] && extra+=(-dict="$OUT/dict/$t.dict")
  [ "$t" = modbus_rtu ] && extra+=(-max_len=1024 -len_control=0)  # slow: long inputs from the start
  [ "$t" = modbus_tcp ] && extra+=(-max_len=2048 -len_control=0)
  mkdir -p "$OUT/artifacts/$t" "$OUT/corpus/$t"
  "$OUT/bin/fuzz_$t" -max_total_time="$SECS" -timeout=5 -rss_limit_mb=2048 -print_final_stats=1 \
    -artifact_prefix="$OUT/artifacts/$t/" "${extra[@]}" "$OUT/corpus/$t" >"$OUT/logs/$t.log" 2>&1
  echo $? >"$OUT/logs/$t.rc"
}
echo "fuzz: running ${TARGETS[*]} for ${SECS}s each ($PAR at a time); logs in $OUT/logs"
pids=()
for t in "${TARGETS[@]}"; do
  run "$t" &
  pids+=($!)
  if [ ${#pids[@]} -ge "$PAR" ]; then wait "${pids[0]}"; pids=("${pids[@]:1}"); fi
done
for p in "${pids[@]}"; do wait "$p"; done

failed=0
for t in "${TARGETS[@]}"; do
  log=$OUT/logs/$t.log
  rc=$(cat "$OUT/logs/$t.rc" 2>/dev/null || echo 99)
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  last=$(grep -E '^#[0-9]+' "$log" | tail -1)
  cov=$(echo "$last" | sed -nE 's/.*cov: ([0-9]+).*/\1/p')
  ft=$(echo "$last" | sed -nE 's/.*ft: ([0-9]+).*/\1/p')
  corp=$(echo "$last" | sed -nE 's/.*corp: ([0-9]+).*/\1/p')
  if [ "$rc" -eq 0 ]; then
    echo "fuzz: ok   $t: ${execs:-?} executions, cov ${cov:-?}, ft ${ft:-?}, corpus ${corp:-?}"
  else
    failed=1
    what=$(grep -m1 -E '^==[0-9]+==ERROR|^SUMMARY|ERROR: libFuzzer|runtime error|^fuzz_' "$log" || true)
    echo "fuzz: FAIL $t (exit $rc): ${what:-see $log}"
    ls "$OUT/artifacts/$t"/* 2>/dev/null | sed 's/^/      input: /'
  fi
done
exit $failed
