openapi: 3.0.3
info:
  title: millkin job service
  version: 0.1.0
  description: |
    Dry-milling breakage kinetics as jobs, after OGC API - Processes Part 1: Core. Submit a spec to a
    process (`pbm`, `dem-impact`, `study`), follow the job, fetch its JSON results or its HDF5 arrays.
    Errors are RFC 9457 problem details (`application/problem+json`); validation errors list each bad
    field by its JSON pointer. With a token configured, POST and DELETE need `Authorization: Bearer`;
    with a read token configured, reads need it (or the write token), except /, /health and
    /openapi.yaml. A known path asked with another method answers 405 with `Allow`.
servers:
  - url: http://127.0.0.1:8080
tags:
  - name: service
  - name: processes
  - name: jobs
paths:
  /:
    get:
      tags: [service]
      operationId: landing
      summary: Landing page with links to the API description, processes and jobs
      responses:
        '200':
          description: Landing page
          content:
            application/json:
              schema: {$ref: '#/components/schemas/Landing'}
  /health:
    get:
      tags: [service]
      operationId: health
      summary: Liveness, with the engine version and queue state
      responses:
        '200':
          description: The server and its job store answer
          content:
            application/json:
              schema: {$ref: '#/components/schemas/Health'}
        '503':
          $ref: '#/components/responses/Unavailable'
  /conformance:
    get:
      tags: [service]
      operationId: conformance
      summary: The OGC API - Processes conformance classes implemented
      responses:
        '200':
          description: Conformance declaration
          content:
            application/json:
              schema:
                type: object
                required: [conformsTo]
                properties:
                  conformsTo:
                    type: array
                    items: {type: string}
        '401':
          $ref: '#/components/responses/Unauthorized'
  /metrics:
    get:
      tags: [service]
      operationId: metrics
      summary: Counters and gauges in the Prometheus text format
      responses:
        '200':
          description: Prometheus text exposition format 0.0.4
          content:
            text/plain:
              schema: {type: string}
  /openapi.yaml:
    get:
      tags: [service]
      operationId: openapi
      summary: This document
      responses:
        '200':
          description: The OpenAPI document
          content:
            application/yaml:
              schema: {type: string}
        '404':
          $ref: '#/components/responses/NotFound'
  /processes:
    get:
      tags: [processes]
      operationId: listProcesses
      summary: The processes this server runs
      responses:
        '200':
          description: Process list
          content:
            application/json:
              schema: {$ref: '#/components/schemas/ProcessList'}
  /processes/{processID}:
    parameters:
      - $ref: '#/components/parameters/processID'
    get:
      tags: [processes]
      operationId: describeProcess
      summary: One process, with the JSON Schema of its input
      responses:
        '200':
          description: Process description
          content:
            application/json:
              schema: {$ref: '#/components/schemas/Process'}
        '404':
          $ref: '#/components/responses/NotFound'
  /processes/{processID}/execution:
    parameters:
      - $ref: '#/components/parameters/processID'
    post:
      tags: [jobs]
      operationId: execute
      summary: Validate a spec and queue it as a job (asynchronous; never runs in the request)
      security:
        - bearer: []
        - {}
      parameters:
        - name: Idempotency-Key
          in: header
          required: false
          description: Same key and body return the first job; same key and another body give 422; a
            retry while the first request is still being processed gives 409.
          schema: {type: string, maxLength: 255}
        - name: reuse
          in: query
          required: false
          description: With `false`, run the spec even when a job with an identical canonical spec and
            engine version already has stored results.
          schema: {type: string, enum: ['true', 'false']}
      requestBody:
        required: true
        description: >-
          The process's input; its schema is `inputs` of GET /processes/{processID}. The OGC
          execute form {"inputs": SPEC, "response": "document"} is accepted too and runs SPEC.
        content:
          application/json:
            schema:
              oneOf:
                - $ref: 'schemas/pbm.schema.json'
                - $ref: 'schemas/dem-impact.schema.json'
                - $ref: 'schemas/study.schema.json'
                - type: object
                  required: [inputs]
                  properties:
                    inputs: {type: object}
                    outputs: {type: object}
                    response: {type: string, enum: [document]}
                  additionalProperties: false
      responses:
        '201':
          description: Job created (or, with a replayed Idempotency-Key, the first job)
          headers:
            Location:
              description: /jobs/{jobID}
              required: true
              schema: {type: string}
            Idempotent-Replayed:
              description: "`true` when this answers a repeated Idempotency-Key"
              schema: {type: string}
          content:
            application/json:
              schema: {$ref: '#/components/schemas/JobStatus'}
        '400':
          $ref: '#/components/responses/BadRequest'
        '401':
          $ref: '#/components/responses/Unauthorized'
        '404':
          $ref: '#/components/responses/NotFound'
        '409':
          $ref: '#/components/responses/Conflict'
        '411':
          $ref: '#/components/responses/LengthRequired'
        '413':
          $ref: '#/components/responses/PayloadTooLarge'
        '415':
          $ref: '#/components/responses/UnsupportedMediaType'
        '422':
          $ref: '#/components/responses/Unprocessable'
        '503':
          $ref: '#/components/responses/Unavailable'
        '507':
          $ref: '#/components/responses/StorageFull'
  /processes/{processID}/estimate:
    parameters:
      - name: processID
        in: path
        required: true
        schema: {type: string}
    post:
      tags: [processes]
      operationId: estimate
      summary: Validate a spec and estimate its cost (particles, time step, steps, memory, CPU s); no job is made
      security: [{bearer: []}, {}]
      requestBody:
        required: true
        description: The same body as an execution.
        content:
          application/json:
            schema: {type: object}
      responses:
        '200':
          description: The spec is valid; `estimate` is the process's cost model (null for a process without one)
          content:
            application/json:
              schema:
                type: object
                required: [processID, valid, estimate]
                properties:
                  processID: {type: string}
                  valid: {type: boolean}
                  estimate: {type: object, nullable: true}
                  note: {type: string}
        '400':
          $ref: '#/components/responses/BadRequest'
        '401':
          $ref: '#/components/responses/Unauthorized'
        '404':
          $ref: '#/components/responses/NotFound'
        '415':
          $ref: '#/components/responses/UnsupportedMediaType'
        '422':
          $ref: '#/components/responses/Unprocessable'
  /jobs:
    get:
      tags: [jobs]
      operationId: listJobs
      summary: Jobs in submission order, filtered and paged
      parameters:
        - name: status
          in: query
          schema: {$ref: '#/components/schemas/StatusCode'}
        - name: process
          in: query
          schema: {type: string}
        - name: processID
          in: query
          description: The OGC name of the `process` filter (used when `process` is absent)
          schema: {type: string}
        - name: limit
          in: query
          schema: {type: integer, minimum: 1, maximum: 1000, default: 100}
        - name: after
          in: query
          description: Cursor from a `next` link
          schema: {type: integer, minimum: 0}
      responses:
        '200':
          description: One page of jobs; a `next` link when more follow
          content:
            application/json:
              schema: {$ref: '#/components/schemas/JobList'}
        '400':
          $ref: '#/components/responses/BadRequest'
  /jobs/{jobID}:
    parameters:
      - $ref: '#/components/parameters/jobID'
    get:
      tags: [jobs]
      operationId: getStatus
      summary: Status of one job
      responses:
        '200':
          description: Job status
          content:
            application/json:
              schema: {$ref: '#/components/schemas/JobStatus'}
        '404':
          $ref: '#/components/responses/NotFound'
    delete:
      tags: [jobs]
      operationId: dismiss
      summary: Cancel a queued or running job (cooperatively), or dismiss a finished one
      security:
        - bearer: []
        - {}
      responses:
        '200':
          description: The job, now dismissed
          content:
            application/json:
              schema: {$ref: '#/components/schemas/JobStatus'}
        '401':
          $ref: '#/components/responses/Unauthorized'
        '404':
          $ref: '#/components/responses/NotFound'
  /jobs/{jobID}/results:
    parameters:
      - $ref: '#/components/parameters/jobID'
    get:
      tags: [jobs]
      operationId: getResult
      summary: JSON results of a successful job (or, with f=text, the process's readable report)
      parameters:
        - name: f
          in: query
          required: false
          schema: {type: string, enum: [json, text], default: json}
      responses:
        '200':
          description: Summary and the list of arrays in the HDF5 file
          content:
            application/json:
              schema: {$ref: '#/components/schemas/Results'}
            text/plain:
              schema: {type: string}
        '400':
          $ref: '#/components/responses/BadRequest'
        '404':
          $ref: '#/components/responses/NotFound'
  /jobs/{jobID}/results.h5:
    parameters:
      - $ref: '#/components/parameters/jobID'
    get:
      tags: [jobs]
      operationId: getResultFile
      summary: The job's result arrays as one HDF5 file
      responses:
        '200':
          description: HDF5 file; units and descriptions are dataset attributes
          headers:
            Millkin-Checksum:
              description: "fnv1a64:<16 hex digits> of the file (FNV-1a 64-bit; detects corruption, not forgery)"
              schema: {type: string}
          content:
            application/x-hdf5:
              schema: {type: string, format: binary}
        '404':
          $ref: '#/components/responses/NotFound'
        '500':
          $ref: '#/components/responses/ServerError'
components:
  securitySchemes:
    bearer:
      type: http
      scheme: bearer
      description: Needed for POST and DELETE when the server was started with --token / MILLKIN_TOKEN
  parameters:
    processID:
      name: processID
      in: path
      required: true
      schema: {type: string}
    jobID:
      name: jobID
      in: path
      required: true
      schema: {type: string}
  responses:
    BadRequest:
      description: Malformed JSON, invalid input (each bad field by pointer) or an invalid parameter
      content:
        application/problem+json:
          schema: {$ref: '#/components/schemas/Problem'}
    Unauthorized:
      description: Missing or wrong bearer token
      headers:
        WWW-Authenticate:
          required: true
          schema: {type: string}
      content:
        application/problem+json:
          schema: {$ref: '#/components/schemas/Problem'}
    NotFound:
      description: No such process, job or route; or results not ready (result-not-ready) or the job failed (job-failed)
      content:
        application/problem+json:
          schema: {$ref: '#/components/schemas/Problem'}
    Conflict:
      description: The first request with this Idempotency-Key is still being processed
      content:
        application/problem+json:
          schema: {$ref: '#/components/schemas/Problem'}
    StorageFull:
      description: The stored results have reached the server's quota (--result-quota-bytes); dismiss finished jobs
      content:
        application/problem+json:
          schema: {$ref: '#/components/schemas/Problem'}
    PayloadTooLarge:
      description: The body exceeds the server's limit
      content:
        application/problem+json:
          schema: {$ref: '#/components/schemas/Problem'}
    LengthRequired:
      description: The body came chunked; send it with a Content-Length (checked against the limit before it is read)
      content:
        application/problem+json:
          schema: {$ref: '#/components/schemas/Problem'}
    UnsupportedMediaType:
      description: The body is not application/json
      content:
        application/problem+json:
          schema: {$ref: '#/components/schemas/Problem'}
    Unprocessable:
      description: The Idempotency-Key was used with a different body
      content:
        application/problem+json:
          schema: {$ref: '#/components/schemas/Problem'}
    Unavailable:
      description: The queue is full (or the job store is unreachable); retry after the given seconds
      headers:
        Retry-After:
          required: true
          schema: {type: integer}
      content:
        application/problem+json:
          schema: {$ref: '#/components/schemas/Problem'}
    ServerError:
      description: The result file is missing or its stored path is refused
      content:
        application/problem+json:
          schema: {$ref: '#/components/schemas/Problem'}
  schemas:
    Link:
      type: object
      required: [href, rel]
      properties:
        href: {type: string}
        rel: {type: string}
        type: {type: string}
        title: {type: string}
      additionalProperties: false
    Links:
      type: array
      items: {$ref: '#/components/schemas/Link'}
    Landing:
      type: object
      required: [title, links]
      properties:
        title: {type: string}
        description: {type: string}
        links: {$ref: '#/components/schemas/Links'}
      additionalProperties: false
    Health:
      type: object
      required: [status, engineVersion, workers, queued, running, queueLimit, jobs]
      properties:
        status: {type: string, enum: [ok]}
        engineVersion: {type: string}
        workers: {type: integer, minimum: 1}
        queued: {type: integer, minimum: 0}
        running: {type: integer, minimum: 0}
        queueLimit: {type: integer, minimum: 1}
        jobs: {type: integer, minimum: 0}
      additionalProperties: false
    ProcessSummary:
      type: object
      required: [id, title, description, version, jobControlOptions, links]
      properties:
        id: {type: string}
        title: {type: string}
        description: {type: string}
        version: {type: string}
        jobControlOptions:
          type: array
          items: {type: string, enum: [async-execute, dismiss]}
        links: {$ref: '#/components/schemas/Links'}
      additionalProperties: false
    ProcessList:
      type: object
      required: [processes, links]
      properties:
        processes:
          type: array
          items: {$ref: '#/components/schemas/ProcessSummary'}
        links: {$ref: '#/components/schemas/Links'}
      additionalProperties: false
    Process:
      type: object
      required: [id, title, description, version, jobControlOptions, links, inputs, outputs]
      properties:
        id: {type: string}
        title: {type: string}
        description: {type: string}
        version: {type: string}
        jobControlOptions:
          type: array
          items: {type: string, enum: [async-execute, dismiss]}
        links: {$ref: '#/components/schemas/Links'}
        inputs:
          type: object
          description: JSON Schema (draft-07) of the spec; the same file the server validates with
        outputs:
          type: object
      additionalProperties: false
    StatusCode:
      type: string
      enum: [accepted, running, successful, failed, dismissed]
    JobStatus:
      type: object
      required: [jobID, processID, type, status, message, progress, created, updated, engineVersion, inputHash, attempts, links]
      properties:
        jobID: {type: string}
        processID: {type: string}
        type: {type: string, enum: [process]}
        status: {$ref: '#/components/schemas/StatusCode'}
        message: {type: string}
        progress: {type: integer, minimum: 0, maximum: 100}
        created: {type: string, format: date-time}
        started: {type: string, format: date-time}
        finished: {type: string, format: date-time}
        updated: {type: string, format: date-time}
        engineVersion: {type: string}
        inputHash:
          type: string
          description: FNV-1a 64 of the process id, the canonical spec and the engine version
          pattern: '^fnv1a64:[0-9a-f]{16}$'
        attempts:
          type: integer
          minimum: 0
          description: Times a worker started the job (a server crash mid-run makes it more than one)
        reusedFrom:
          type: string
          description: The job whose stored results an identical spec reused
        links: {$ref: '#/components/schemas/Links'}
      additionalProperties: false
    JobList:
      type: object
      required: [jobs, links]
      properties:
        jobs:
          type: array
          items: {$ref: '#/components/schemas/JobStatus'}
        links: {$ref: '#/components/schemas/Links'}
      additionalProperties: false
    ArrayInfo:
      type: object
      required: [name, shape, units, description]
      properties:
        name: {type: string, description: HDF5 dataset path}
        shape:
          type: array
          items: {type: integer, minimum: 0}
        units: {type: string}
        description: {type: string}
      additionalProperties: false
    Results:
      type: object
      required: [jobID, processID, engineVersion, inputHash, summary, arrays, resultChecksum, links]
      properties:
        jobID: {type: string}
        processID: {type: string}
        engineVersion: {type: string}
        inputHash: {type: string}
        summary:
          type: object
          description: The process's JSON summary (effectiveness factors, PSD statistics, fit results)
        arrays:
          type: array
          items: {$ref: '#/components/schemas/ArrayInfo'}
        resultChecksum: {type: string, pattern: '^fnv1a64:[0-9a-f]{16}$'}
        links: {$ref: '#/components/schemas/Links'}
      additionalProperties: false
    FieldError:
      type: object
      required: [pointer, reason]
      properties:
        pointer: {type: string, description: 'RFC 6901 JSON pointer into the spec ("/query/NAME" for a query parameter)'}
        reason: {type: string}
      additionalProperties: false
    Problem:
      type: object
      description: RFC 9457 problem details
      required: [type, title, status, detail]
      properties:
        type: {type: string}
        title: {type: string}
        status: {type: integer, minimum: 400, maximum: 599}
        detail: {type: string}
        instance: {type: string}
        errors:
          type: array
          items: {$ref: '#/components/schemas/FieldError'}
      additionalProperties: false
