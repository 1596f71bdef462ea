"""A GIF streamed to disk one frame at a time (flat memory in the number of frames).

matplotlib's ``PillowWriter`` keeps every frame as a PIL image until the end, and Pillow's
``save_all`` keeps them all too; here each frame is encoded by Pillow and written at once.
"""

from __future__ import annotations

import io as _io
import struct


class StreamingGifWriter:
    """A looping GIF written frame by frame (constant memory), each frame encoded by Pillow.

    Each RGB frame is quantised to its own 256-colour palette (stored as the
    frame's local colour table) and LZW-encoded by Pillow; only the bytes of
    the image block are kept, so nothing accumulates between frames.  The
    fast-octree quantiser takes ~3 ms for a 400 px frame (median cut ~30 ms)
    for a colour error of at most ~14/255 on anti-aliased line art; frames
    with at most 256 colours come out exact.

    Parameters
    ----------
    fh : binary file object
    size : (width, height) in pixels
    fps : float
    """

    def __init__(self, fh, size, fps):
        self.fh, self.size = fh, tuple(int(v) for v in size)
        self.delay = max(1, int(round(100.0 / fps)))      # GIF delays are in 1/100 s
        self.frames = 0
        w, h = self.size
        fh.write(b"GIF89a" + struct.pack("<HHBBB", w, h, 0x70, 0, 0))  # no global colour table
        fh.write(b"\x21\xff\x0bNETSCAPE2.0\x03\x01\x00\x00\x00")        # loop forever

    def add(self, rgb):
        """Append one frame, an (H, W, 3) uint8 array."""
        from PIL import Image

        if rgb.shape[1::-1] != self.size:
            raise ValueError(f"frame size {rgb.shape[1::-1]} != {self.size}")
        im = Image.fromarray(rgb, "RGB").quantize(256, method=Image.Quantize.FASTOCTREE,
                                                  dither=Image.Dither.NONE)
        buf = _io.BytesIO()
        im.save(buf, format="GIF", optimize=False)
        self.fh.write(b"\x21\xf9\x04\x04" + struct.pack("<H", self.delay) + b"\x00\x00")  # disposal 1
        self.fh.write(_image_block(buf.getvalue()))
        self.frames += 1

    def close(self):
        self.fh.write(b"\x3b")


def _image_block(gif):
    """The image descriptor (with the colour table made local) and LZW data of a one-frame GIF."""
    packed = gif[10]
    pos = 13
    table = b""
    if packed & 0x80:
        bits = packed & 0x07
        table = gif[pos:pos + 3 * 2 ** (bits + 1)]
        pos += len(table)
    while gif[pos] == 0x21:                     # skip extensions (comment, graphic control)
        pos += 2
        while gif[pos]:
            pos += gif[pos] + 1
        pos += 1
    if gif[pos] != 0x2C:
        raise RuntimeError("unexpected GIF layout from Pillow")
    desc = bytearray(gif[pos:pos + 10])
    pos += 10
    if not desc[9] & 0x80:                       # move the global table into the frame
        desc[9] = 0x80 | (desc[9] & 0x40) | bits
    else:
        table = b""
    end = pos + 1                                # LZW minimum code size, then sub-blocks
    while gif[end]:
        end += gif[end] + 1
    return bytes(desc) + table + gif[pos:end + 1]
