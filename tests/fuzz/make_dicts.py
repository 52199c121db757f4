#!/usr/bin/env python3
"""Writes the libFuzzer dictionaries: spec.dict (JSON tokens, every property name and string enum value of
api/schemas/) and http.dict (request tokens). Run again when the schemas change: python3 tests/fuzz/make_dicts.py"""
import json
import os

here = os.path.dirname(os.path.abspath(__file__))
schemas = os.path.join(here, '..', '..', 'api', 'schemas')


def entry(token):  # libFuzzer's format: printable ASCII, with \\, \" and \xHH escapes only
    out = ''
    for b in (token if isinstance(token, bytes) else token.encode()):
        c = chr(b)
        out += '\\\\' if c == '\\' else '\\"' if c == '"' else c if 32 <= b < 127 else '\\x%02X' % b
    return '"' + out + '"\n'


names = set()


def walk(node):
    if isinstance(node, dict):
        for k, v in node.items():
            if k == 'properties' and isinstance(v, dict):
                names.update(v.keys())
            if k in ('enum', 'const'):
                names.update(e for e in (v if isinstance(v, list) else [v]) if isinstance(e, str))
            walk(v)
    elif isinstance(node, list):
        for x in node:
            walk(x)


for f in sorted(os.listdir(schemas)):
    walk(json.load(open(os.path.join(schemas, f))))
json_tokens = ['{', '}', '[', ']', ':', ',', '"', 'true', 'false', 'null', '-1', '0', '1e308', '-0.0', '1e-320',
               '2147483648', '9007199254740993', '\\u0000', '\\ud800', b'\xff']
with open(os.path.join(here, 'spec.dict'), 'w') as d:
    d.write('# libFuzzer dictionary of the spec targets; written by make_dicts.py\n')
    d.writelines(entry(t) for t in json_tokens)
    d.writelines(entry('"' + n + '"') for n in sorted(names))

job = '/jobs/00000000000000000000000000000003'
http_tokens = ['GET ', 'POST ', 'DELETE ', 'HEAD ', 'OPTIONS ', 'PUT ', ' HTTP/1.1\r\n', ' HTTP/1.0\r\n', '\r\n',
               '\r\n\r\n', 'Host: ', 'Content-Length: ', 'Content-Type: ', 'application/json',
               'application/json; charset=utf-8', 'Transfer-Encoding: chunked', 'Authorization: Bearer fuzz-token',
               'Idempotency-Key: ', 'Connection: close', 'Expect: 100-continue', 'Range: bytes=',
               'Accept-Encoding: gzip', '/processes', '/processes/pbm/execution', '/processes/dem-impact/execution',
               '/processes/study/execution', '/jobs', job, '/results', '/results.h5', '?status=', '&limit=',
               '&after=', '?f=text', '?reuse=false', '%FF', '%00', '%C3%28']
with open(os.path.join(here, 'http.dict'), 'w') as d:
    d.write('# libFuzzer dictionary of the HTTP target; written by make_dicts.py\n')
    d.writelines(entry(t) for t in http_tokens)
