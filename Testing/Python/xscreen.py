"""What a person sees: pixels read back from the X server (xwd), not from an off-screen render.

Shared by the VTK module's window tests and the ParaView GUI test (Plugin/Testing). Debian's VTK
and ParaView draw through X; a window's pixels as the X server holds them are what a VNC viewer,
a forwarded display or a screenshot shows. `xwd` (package x11-apps) dumps them; `parse_xwd` reads
the dump (X Window Dump format, version 7) without any image library.
"""
import os
import select
import struct
import subprocess
import time

import numpy as np

XWD_HEADER = struct.Struct(">25I")  # 25 big-endian CARD32 fields, then the window name


def parse_xwd(data):
    """An XWD dump of a TrueColor screen or window -> (h, w, 3) uint8 RGB, rows top first."""
    fields = XWD_HEADER.unpack_from(data, 0)
    (header_size, version, pixmap_format, _depth, width, height, _xoffset, byte_order,
     _unit, _bit_order, _pad, bits_per_pixel, bytes_per_line, visual_class, red_mask,
     green_mask, blue_mask, _bits_per_rgb, _entries, ncolors) = fields[:20]
    if version != 7 or pixmap_format != 2:  # 2: ZPixmap
        raise ValueError(f"not a ZPixmap XWD dump (version {version}, format {pixmap_format})")
    if visual_class not in (4, 5) or bits_per_pixel not in (24, 32):  # TrueColor, DirectColor
        raise ValueError(f"unsupported XWD visual (class {visual_class}, {bits_per_pixel} bpp)")
    start = header_size + 12 * ncolors  # colour map entries: 12 bytes each
    rows = np.frombuffer(data, dtype=np.uint8, count=bytes_per_line * height, offset=start)
    size = bits_per_pixel // 8
    pixels = rows.reshape(height, bytes_per_line)[:, : size * width].reshape(height, width, size)
    if byte_order != 0:  # MSBFirst
        pixels = pixels[..., ::-1]
    words = np.zeros((height, width), dtype=np.uint32)
    for k in range(size):  # little-endian bytes of each pixel value
        words |= pixels[..., k].astype(np.uint32) << (8 * k)
    rgb = np.empty((height, width, 3), dtype=np.uint8)
    for channel, mask in enumerate((red_mask, green_mask, blue_mask)):
        shift = (mask & -mask).bit_length() - 1
        rgb[..., channel] = (words >> shift) & (mask >> shift)
    return rgb


def grab(display, window=None):
    """The screen of `display` (":N"), or one window of it by X id, as (h, w, 3) uint8."""
    target = ["-id", str(window)] if window is not None else ["-root"]
    env = dict(os.environ, DISPLAY=display)
    result = subprocess.run(["xwd", "-silent", *target], env=env, capture_output=True,
                            timeout=60)
    if result.returncode != 0:
        raise RuntimeError(f"xwd failed ({result.returncode}): {result.stderr.decode()[-500:]}")
    return parse_xwd(result.stdout)


def window_id(render_window):
    """The X window id of a vtkXOpenGLRenderWindow (its generic id is a SWIG-style pointer
    string such as '_3800002_p_void')."""
    text = render_window.GetGenericWindowId()
    return int(text.strip("_").split("_")[0], 16)


def region_of_colour(rgb, colour):
    """The bounding box (top, bottom, left, right; exclusive ends) of the pixels that have
    exactly `colour` (RGB bytes), or None."""
    mask = np.all(rgb == np.asarray(colour, dtype=np.uint8), axis=-1)
    rows, cols = np.nonzero(mask.any(axis=1))[0], np.nonzero(mask.any(axis=0))[0]
    if rows.size == 0:
        return None
    return int(rows[0]), int(rows[-1]) + 1, int(cols[0]), int(cols[-1]) + 1


class Xvfb:
    """A virtual X server of its own (a free display number chosen by the server itself), so that
    a test can run a GUI, read its screen and send it mouse input without touching any other
    display. -noreset: the server stays up between clients."""

    def __init__(self, width=1400, height=900):
        read, write = os.pipe()
        self.process = subprocess.Popen(
            ["Xvfb", "-displayfd", str(write), "-screen", "0", f"{width}x{height}x24",
             "-noreset", "-nolisten", "tcp"],
            pass_fds=(write,), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        os.close(write)
        number = b""
        deadline = time.monotonic() + 30
        with os.fdopen(read, "rb", buffering=0) as pipe:
            while not number.endswith(b"\n"):
                left = deadline - time.monotonic()
                if left <= 0 or not select.select([pipe], [], [], left)[0]:
                    break
                chunk = pipe.read(1)
                if not chunk:
                    break
                number += chunk
        if not number.strip().isdigit():
            self.close()
            raise RuntimeError("Xvfb did not start (no display number)")
        self.display = ":" + number.decode().strip()

    def env(self, base=None):
        env = dict(os.environ if base is None else base, DISPLAY=self.display)
        env.pop("XAUTHORITY", None)  # this server has no access control (no -auth)
        return env

    def grab(self):
        return grab(self.display)

    def xdotool(self, *args):
        subprocess.run(["xdotool", *map(str, args)], env=self.env(), check=True, timeout=60)

    def close(self):
        stop(self.process)


def stop(process, timeout=10):
    """Ends a child process: terminate, then kill if it has not gone within `timeout` s."""
    if process.poll() is None:
        process.terminate()
        try:
            process.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait()
