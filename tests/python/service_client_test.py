#!/usr/bin/python3
"""The primesh service from a client that is not ours: Debian's python3-grpcio with stubs that
protoc and grpc_python_plugin generated from proto/primesh/v1. Starts primesh-server on
127.0.0.1 port 0 with a temporary data dir and runs the whole flow: resumable upload with
crc32c per chunk, CreateJob, WatchJob, ReadArtifact with sha256 checks, the inline result, the
health service and server reflection, and a bad request; mesh.drc is decoded with Debian's
draco_decoder."""

import argparse
import hashlib
import os
import random
import shutil
import subprocess
import sys
import tempfile
import unittest

ARGS = None


def crc32c(data, crc=0):
    """CRC-32C (Castagnoli), bitwise table; the same values as the server's."""
    table = crc32c.table
    crc ^= 0xFFFFFFFF
    for b in data:
        crc = (crc >> 8) ^ table[(crc ^ b) & 0xFF]
    return crc ^ 0xFFFFFFFF


def _table():
    t = []
    for b in range(256):
        c = b
        for _ in range(8):
            c = (c >> 1) ^ (0x82F63B78 if c & 1 else 0)
        t.append(c)
    return t


crc32c.table = _table()


def box_scan(points, seed):
    rng = random.Random(seed)
    lines = []
    for _ in range(points):
        p = [rng.random(), rng.random() * 0.8, rng.random() * 0.6]
        axis = rng.randrange(3)
        p[axis] = [1.0, 0.8, 0.6][axis] * rng.randrange(2)
        lines.append("%.6f %.6f %.6f\n" % tuple(p))
    return "".join(lines).encode()


def varint(n):
    out = bytearray()
    while True:
        b = n & 0x7F
        n >>= 7
        out.append(b | (0x80 if n else 0))
        if not n:
            return bytes(out)


class ServiceFromPython(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        sys.path.insert(0, ARGS.stubs)
        global pb, res, rpc, grpc
        import grpc
        from primesh.v1 import reconstruction_service_pb2 as pb
        from primesh.v1 import resources_pb2 as res
        from primesh.v1 import reconstruction_service_pb2_grpc as rpc
        cls.dir = tempfile.mkdtemp(prefix="primesh-py-")
        cls.log = open(cls.dir + "/server.log", "wb")
        cls.server = subprocess.Popen(
            [ARGS.server, "--listen", "127.0.0.1:0", "--data-dir", cls.dir + "/data",
             "--threads-per-job", "1"],
            stdout=subprocess.PIPE, stderr=cls.log)
        line = cls.server.stdout.readline().decode().strip()
        assert line.startswith("listening on "), line
        cls.address = line[len("listening on "):]
        cls.channel = grpc.insecure_channel(cls.address)
        grpc.channel_ready_future(cls.channel).result(timeout=20)
        cls.stub = rpc.ReconstructionStub(cls.channel)

    @classmethod
    def tearDownClass(cls):
        cls.channel.close()
        cls.server.terminate()
        try:
            code = cls.server.wait(timeout=20)
        except subprocess.TimeoutExpired:
            cls.server.kill()
            code = None
        cls.server.stdout.close()
        cls.log.close()
        shutil.rmtree(cls.dir, ignore_errors=True)
        assert code == 0, "SIGTERM should end the server with exit 0, got %r" % code

    def upload(self, data):
        upload = self.stub.StartUpload(
            pb.StartUploadRequest(size_bytes=len(data), sha256=hashlib.sha256(data).hexdigest(),
                                  file_name="box.xyz"), timeout=10)
        size = upload.chunk_size

        def chunks(start):
            for off in range(start, len(data), size):
                piece = data[off:off + size]
                yield pb.WriteUploadRequest(name=upload.name, write_offset=off, data=piece,
                                            crc32c=crc32c(piece))
        # The first chunk alone, as if the connection broke; QueryUpload tells where to go on.
        first = self.stub.WriteUpload(iter(list(chunks(0))[:1]), timeout=30)
        self.assertEqual(first.committed_size, min(size, len(data)))
        queried = self.stub.QueryUpload(pb.QueryUploadRequest(name=upload.name), timeout=10)
        done = self.stub.WriteUpload(chunks(queried.committed_size), timeout=30)
        self.assertEqual(done.state, res.Upload.COMPLETE)
        return done

    def test_whole_flow(self):
        data = box_scan(3000, 5) + b"# pad\n" * 400000  # ~2.5 MiB: several chunks
        upload = self.upload(data)
        job = self.stub.CreateJob(pb.CreateJobRequest(upload=upload.name, request_id="py-1"),
                                  timeout=10)
        again = self.stub.CreateJob(pb.CreateJobRequest(upload=upload.name, request_id="py-1"),
                                    timeout=10)
        self.assertEqual(job.name, again.name)
        snapshots = list(self.stub.WatchJob(pb.WatchJobRequest(name=job.name), timeout=60))
        final = snapshots[-1]
        self.assertEqual(final.state, res.Job.SUCCEEDED, final.error.message)
        self.assertEqual(final.result.points, 3000)
        kinds = set()
        for artifact in final.result.artifacts:
            kinds.add(artifact.kind)
            blob = bytearray()
            for chunk in self.stub.ReadArtifact(
                    pb.ReadArtifactRequest(job=job.name, kind=artifact.kind), timeout=30):
                self.assertEqual(crc32c(chunk.data), chunk.crc32c)
                self.assertEqual(chunk.offset, len(blob))
                blob += chunk.data
            self.assertEqual(len(blob), artifact.size_bytes)
            self.assertEqual(hashlib.sha256(blob).hexdigest(), artifact.sha256)
        self.assertTrue({res.LABELS, res.PRIMITIVES, res.REPORT, res.CURVES, res.MESH_DRACO,
                         res.MESH_GLB, res.MESH_PLY} <= kinds)
        # Decoded by Debian's draco_decoder: the mesh is readable outside our code.
        drc = os.path.join(self.dir, "mesh.drc")
        with open(drc, "wb") as f:
            for chunk in self.stub.ReadArtifact(
                    pb.ReadArtifactRequest(job=job.name, kind=res.MESH_DRACO), timeout=30):
                f.write(chunk.data)
        ply = os.path.join(self.dir, "decoded.ply")
        decoder = shutil.which("draco_decoder")
        self.assertIsNotNone(decoder, "draco_decoder (Debian package draco) is missing")
        subprocess.run([decoder, "-i", drc, "-o", ply], check=True, timeout=60,
                       stdout=subprocess.DEVNULL)
        with open(ply, "rb") as f:
            header = f.read(1024)
        self.assertIn(b"element face", header)
        result = self.stub.GetJobResult(pb.GetJobResultRequest(name=job.name), timeout=10)
        self.assertEqual(result.summary.points, 3000)
        curves = result.curves
        self.assertEqual(len(curves.curve_offsets), result.summary.curves + 1)
        self.assertEqual(len(curves.positions), 3 * curves.curve_offsets[-1])
        self.assertEqual(len(curves.point_kinds), curves.curve_offsets[-1])
        listed = self.stub.ListJobs(pb.ListJobsRequest(filter="state = SUCCEEDED"), timeout=10)
        self.assertIn(job.name, [j.name for j in listed.jobs])

    def test_bad_request_names_the_field(self):
        with self.assertRaises(grpc.RpcError) as e:
            self.stub.StartUpload(pb.StartUploadRequest(size_bytes=10, sha256="nope"), timeout=10)
        self.assertEqual(e.exception.code(), grpc.StatusCode.INVALID_ARGUMENT)
        self.assertIn("sha256", e.exception.details())

    def test_health_and_reflection_without_our_protos(self):
        # grpc.health.v1.Health/Check with an empty HealthCheckRequest: SERVING is status = 1.
        check = self.channel.unary_unary("/grpc.health.v1.Health/Check",
                                         request_serializer=lambda b: b,
                                         response_deserializer=lambda b: b)
        self.assertEqual(check(b"", timeout=10), b"\x08\x01")
        # ServerReflectionRequest{list_services: ""} (field 7) lists our service by name.
        info = self.channel.stream_stream(
            "/grpc.reflection.v1alpha.ServerReflection/ServerReflectionInfo",
            request_serializer=lambda b: b, response_deserializer=lambda b: b)
        replies = list(info(iter([b"\x3a" + varint(0)]), timeout=10))
        self.assertTrue(any(b"primesh.v1.Reconstruction" in r for r in replies))


if __name__ == "__main__":
    parser = argparse.ArgumentParser()
    parser.add_argument("--server", required=True)
    parser.add_argument("--stubs", required=True)
    ARGS, rest = parser.parse_known_args()
    unittest.main(argv=[sys.argv[0]] + rest)
