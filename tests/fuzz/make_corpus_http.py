#!/usr/bin/env python3
"""Writes the seed inputs of fuzz_http into corpus_http/ (run it after changing the format
of tests/fuzz/http/request_text.h): a few valid requests of each route, structured ('S') and
raw ('R')."""
import os

ROUTES = ["healthz", "metrics", "submit", "list", "get", "cancel", "taps", "analysis"]
PARAMS = ["page_size", "page_token", "request_id", "priority", "label", "state", "jobs",
          "reference", "format", "discard", "bootstrap", "method", "curves", "seed"]
AUTH = {"none": 0, "token": 1, "bearer": 2, "raw": 3}


def string(text):
    data = text.encode("latin-1") if isinstance(text, str) else text
    if len(data) < 255:
        return bytes([len(data)]) + data
    return bytes([255, len(data) >> 8, len(data) & 255]) + data


def structured(route, id=None, params=(), auth="none", auth_text="", headers=(), body=b"\0"):
    out = b"S" + bytes([ROUTES.index(route), 0, AUTH[auth]])
    if id is not None:
        out += string(id)
    out += bytes([len(params)])
    for key, value in params:
        out += bytes([PARAMS.index(key)]) + string(value)
    if auth in ("bearer", "raw"):
        out += string(auth_text)
    out += bytes([len(headers)])
    for name, value in headers:
        out += string(name) + string(value)
    return out + body


def scene_body(*changes):
    out = bytes([2, len(changes)])
    for key, value in changes:
        out += string(key) + string(value)
    return out


SEEDS = {
    "healthz": structured("healthz"),
    "metrics": structured("metrics"),
    "submit": structured("submit", params=[("request_id", "r1"), ("priority", "3"),
                                           ("label", "sweep=a")],
                         auth="token", body=scene_body()),
    "submit_taps": structured("submit", auth="token", body=scene_body(("protocol.taps", "7"))),
    "submit_bad_step": structured("submit", auth="token",
                                  body=scene_body(("time_step", "0.01"))),
    "submit_wrong_token": structured("submit", auth="bearer", auth_text="nope",
                                     body=scene_body()),
    "submit_text": structured("submit", auth="token", body=bytes([1]) + string('{"name": ')),
    "submit_huge": structured("submit", auth="token", body=bytes([3, 65]) + string(" ")),
    "list": structured("list", params=[("page_size", "2"), ("state", "SUCCEEDED"),
                                       ("label", "sweep=a")]),
    "list_page": structured("list", params=[("page_token", "3")]),
    "get": structured("get", id="1"),
    "get_name": structured("get", id="jobs/2"),
    "cancel": structured("cancel", id="8", auth="token"),
    "cancel_ended": structured("cancel", id="1", auth="token"),
    "taps": structured("taps", id="1", params=[("page_size", "5"), ("page_token", "2")]),
    "taps_csv": structured("taps", id="1", params=[("format", "csv")]),
    "analysis": structured("analysis", params=[("jobs", "1,2"), ("reference", "1"),
                                               ("bootstrap", "20"), ("curves", "true")]),
    "analysis_logistic": structured("analysis", params=[
        ("jobs", "1,2"), ("reference", "2"), ("method", "logistic"), ("bootstrap", "10"),
        ("discard", "5"), ("seed", "7")]),
    "analysis_short": structured("analysis", params=[("jobs", "1,3"), ("reference", "1")]),
    "analysis_apart": structured("analysis", params=[("jobs", "1,4"), ("reference", "1")]),
    "raw_get": b"RGET /v1/jobs/1 HTTP/1.1\r\nHost: x\r\n\r\n",
    "raw_pipeline": b"RGET /v1/jobs?page_size=1 HTTP/1.1\r\nHost: x\r\n\r\n"
                    b"GET /v1/jobs/2/taps?format=csv HTTP/1.1\r\nHost: x\r\n\r\n",
    "raw_post": b"RPOST /v1/jobs?request_id=raw HTTP/1.1\r\nHost: x\r\n"
                b"Authorization: Bearer fuzz-token\r\nContent-Length: 2\r\n\r\n{}",
    "raw_chunked": b"RPOST /v1/jobs HTTP/1.1\r\nHost: x\r\nTransfer-Encoding: chunked\r\n\r\n"
                   b"2\r\n{}\r\n0\r\n\r\n",
    # What the fuzzer and the probes beside it found (each once a 5xx, an abort or a bad body).
    "found_key_control_char": structured("submit", auth="token",
                                         body=scene_body(("tme_step\x04", "0.01"))),
    "found_key_nul": structured("submit", auth="token", body=scene_body(("\0rotocol.taps", "3"))),
    "found_query_not_utf8": structured("list", params=[("page_token", b"\xcd\xff")]),
    "found_auth_not_ascii": structured("cancel", id="8", auth="bearer", auth_text=b"\xff\x01"),
    "found_bootstrap_huge": structured("analysis", params=[("jobs", "1,2"), ("reference", "1"),
                                                           ("bootstrap", "2000000")]),
    "found_range": structured("get", id="999", headers=[("Range", "bytes=0-5")]),
    "found_chunked": structured("submit", auth="token", body=bytes([4]) + string("{}") + b"\x07"),
    "found_long_key": structured("submit", auth="token", body=scene_body(("x" * 3000, "1"))),
}

if __name__ == "__main__":
    folder = os.path.join(os.path.dirname(os.path.abspath(__file__)), "corpus_http")
    os.makedirs(folder, exist_ok=True)
    for name, data in SEEDS.items():
        with open(os.path.join(folder, name), "wb") as f:
            f.write(data)
