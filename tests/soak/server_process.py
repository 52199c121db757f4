"""The real millkin-server as a child process for the whole-service proofs in tests/soak: started on a free
port, its port read from its start-up line."""
import subprocess, time


def start_server(binary, args, log):
    """Starts BINARY --port 0 ARGS with its output in LOG; returns (process, port) once it listens."""
    p = subprocess.Popen([binary, "--port", "0"] + args, stdout=open(log, "w"), stderr=subprocess.STDOUT)
    deadline = time.time() + 60
    while time.time() < deadline:
        text = open(log).read()
        if "http://127.0.0.1:" in text:
            return p, int(text.split("http://127.0.0.1:")[1].split()[0])
        if p.poll() is not None:
            break
        time.sleep(0.05)
    raise SystemExit("server did not start: " + open(log).read())
