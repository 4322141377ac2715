openapi: 3.1.0
info:
  title: graspd
  description: 'Grasp planning: ranked 6-DoF parallel-jaw grasps for a point cloud, and their evaluation against known shapes. Units: meters, radians, seconds; poses are 16 row-major numbers, quaternions (w, x, y, z).'
  license:
    name: Apache-2.0
  version: 0.1.0
paths:
  /evaluate:
    post:
      tags:
      - handlers
      summary: |-
        Scores grasps against known shapes (inline meshes, primitives, library objects by id) or a
        cloud: per-grasp verdicts in request order and the metrics of DESIGN.md §7.
      operationId: evaluate
      requestBody:
        content:
          application/json:
            schema:
              $ref: '#/components/schemas/EvaluateRequest'
        required: true
      responses:
        '200':
          description: One verdict per grasp and the metrics
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/EvaluateResponse'
        '400':
          description: Malformed request, grasp, shape or cloud
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '401':
          description: The server requires a bearer token and the call lacks it or presents another
          headers:
            WWW-Authenticate:
              schema:
                type: string
              description: '`Bearer realm="graspd"`'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '404':
          description: An object_id the server does not know
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '408':
          description: The body arrived below 500 bytes a second after the client timeout
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '413':
          description: Body, grasps, objects, mesh size, cloud or work budget (closing queries, ground truth × grasps) over the documented limits
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '422':
          description: Well formed but not supported
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '503':
          description: 'Every slot busy and the queue full, or no slot freed within the queue wait: retry after `Retry-After` seconds'
          headers:
            Retry-After:
              schema:
                type: integer
                format: uint64
                minimum: 0
                maximum: 18446744073709551615
              description: Seconds until a retry is likely to be admitted
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '504':
          description: Evaluation took longer than the request timeout
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
      security:
      - {}
      - bearer: []
  /healthz:
    get:
      tags:
      - handlers
      summary: 'Liveness: the process answers.'
      operationId: healthz
      responses:
        '200':
          description: ''
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Status'
  /metrics:
    get:
      tags:
      - handlers
      summary: Metrics in the OpenMetrics text format (what Prometheus scrapes).
      description: A 404 when metrics are off, or served on an address of their own (`--metrics-addr`).
      operationId: metrics
      responses:
        '200':
          description: ''
          content:
            application/openmetrics-text:
              schema:
                type: string
  /openapi.yaml:
    get:
      tags:
      - handlers
      summary: This contract.
      operationId: openapi
      responses:
        '200':
          description: The OpenAPI 3.1 document (a YAML mapping)
          content:
            application/yaml:
              schema:
                type: object
  /plan:
    post:
      tags:
      - handlers
      summary: Plans ranked grasps for a cloud.
      operationId: plan
      requestBody:
        content:
          application/json:
            schema:
              $ref: '#/components/schemas/PlanRequest'
        required: true
      responses:
        '200':
          description: Ranked grasps (possibly none) and the rejection counts
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/PlanResponse'
        '400':
          description: Malformed request, empty or invalid cloud, unknown name
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '401':
          description: The server requires a bearer token and the call lacks it or presents another
          headers:
            WWW-Authenticate:
              schema:
                type: string
              description: '`Bearer realm="graspd"`'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '404':
          description: A task's model_id the server does not know
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '408':
          description: The body arrived below 500 bytes a second after the client timeout
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '413':
          description: Body or cloud over the documented limits
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '422':
          description: Well formed but not supported
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '503':
          description: 'Every slot busy and the queue full, or no slot freed within the queue wait: retry after `Retry-After` seconds'
          headers:
            Retry-After:
              schema:
                type: integer
                format: uint64
                minimum: 0
                maximum: 18446744073709551615
              description: Seconds until a retry is likely to be admitted
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '504':
          description: Planning took longer than the request timeout
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
      security:
      - {}
      - bearer: []
  /readyz:
    get:
      tags:
      - handlers
      summary: 'Readiness: 200 once the pipeline is loaded, 503 before that and while shutting down.'
      operationId: readyz
      responses:
        '200':
          description: ''
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Status'
        '503':
          description: ''
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
  /register:
    post:
      tags:
      - handlers_register
      summary: 'Registers an object model (library id or inline cloud) in a scene cloud: PPF + ICP.'
      operationId: register
      requestBody:
        content:
          application/json:
            schema:
              $ref: '#/components/schemas/RegisterRequest'
        required: true
      responses:
        '200':
          description: The pose, its fitness (low when the scene does not hold the object) and the PPF hypotheses
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/RegisterResponse'
        '400':
          description: Malformed request, empty or invalid cloud, bad tolerance
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '401':
          description: The server requires a bearer token and the call lacks it or presents another
          headers:
            WWW-Authenticate:
              schema:
                type: string
              description: '`Bearer realm="graspd"`'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '404':
          description: Unknown model_id
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '408':
          description: The body arrived below 500 bytes a second after the client timeout
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '413':
          description: Body, scene or inline model over the limits
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '422':
          description: Well formed but not supported
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '503':
          description: 'Every slot busy and the queue full, or no slot freed within the queue wait: retry after `Retry-After` seconds'
          headers:
            Retry-After:
              schema:
                type: integer
                format: uint64
                minimum: 0
                maximum: 18446744073709551615
              description: Seconds until a retry is likely to be admitted
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
        '504':
          description: Registration took longer than the request timeout
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/ErrorBody'
      security:
      - {}
      - bearer: []
components:
  schemas:
    AngleError:
      type: object
      required:
      - mean_deg
      - median_deg
      - count
      properties:
        count:
          type: integer
          format: uint64
          minimum: 0
          maximum: 18446744073709551615
        mean_deg:
          type: number
          format: double
        median_deg:
          type: number
          format: double
      additionalProperties: false
    CameraInfo:
      type: object
      description: |-
        The `sensor_msgs/CameraInfo` fields of a depth camera (ROS 2 names; ROS 1's `K` and `D` are
        accepted too).
      required:
      - k
      properties:
        d:
          type: array
          items:
            type: number
            format: double
        distortion_model:
          type: string
          description: '`plumb_bob` (5 coefficients), `rational_polynomial` (8), or empty for none.'
        height:
          type: integer
          format: uint32
          minimum: 0
          maximum: 4294967295
        k:
          type: array
          items:
            type: number
            format: double
          description: '3×3 row-major: fx 0 cx 0 fy cy 0 0 1.'
          maxItems: 9
          minItems: 9
          prefixItems:
          - exclusiveMinimum: 0.0
            type: number
          - const: 0.0
            type: number
          - type: number
          - const: 0.0
            type: number
          - exclusiveMinimum: 0.0
            type: number
          - type: number
          - const: 0.0
            type: number
          - const: 0.0
            type: number
          - const: 1.0
            type: number
        width:
          type: integer
          format: uint32
          description: The calibrated resolution; must be the image's when given.
          minimum: 0
          maximum: 4294967295
      additionalProperties: false
      oneOf:
      - properties:
          d:
            maxItems: 0
          distortion_model:
            const: ''
      - properties:
          d:
            maxItems: 5
            minItems: 5
          distortion_model:
            const: plumb_bob
        required:
        - distortion_model
        - d
      - properties:
          d:
            maxItems: 8
            minItems: 8
          distortion_model:
            const: rational_polynomial
        required:
        - distortion_model
        - d
    Cloud:
      type: object
      description: |-
        A cloud in the camera frame (a model cloud: in the model's frame): exactly one of `points`,
        `points_b64`, `ply_b64`, `pcd_b64`, `pointcloud2`, `depth`.
      properties:
        depth:
          oneOf:
          - type: 'null'
          - $ref: '#/components/schemas/Depth'
        normals:
          type:
          - array
          - 'null'
          items:
            type: array
            items:
              type: number
              format: double
            maxItems: 3
            minItems: 3
          description: |-
            One outward unit normal per entry of `points` (only with `points`); PLY, PCD and
            PointCloud2 carry theirs in their own fields.
        pcd_b64:
          type:
          - string
          - 'null'
          description: Base64 (standard alphabet, padded) of a PCD file (ascii, binary or binary_compressed).
          contentEncoding: base64
          pattern: ^(?:[A-Za-z0-9+/]{4})*(?:[A-Za-z0-9+/][AQgw]==|[A-Za-z0-9+/]{2}[AEIMQUYcgkosw048]=)?$
        ply_b64:
          type:
          - string
          - 'null'
          description: Base64 (standard alphabet, padded) of a PLY file (ascii or binary).
          contentEncoding: base64
          pattern: ^(?:[A-Za-z0-9+/]{4})*(?:[A-Za-z0-9+/][AQgw]==|[A-Za-z0-9+/]{2}[AEIMQUYcgkosw048]=)?$
        pointcloud2:
          oneOf:
          - type: 'null'
          - $ref: '#/components/schemas/PointCloud2'
        points:
          type:
          - array
          - 'null'
          items:
            type: array
            items:
              type: number
              format: double
            maxItems: 3
            minItems: 3
          minItems: 1
        points_b64:
          type:
          - string
          - 'null'
          description: Base64 (standard alphabet, padded) of little-endian f32 x, y, z, x, y, z, ... (a multiple of 12 bytes).
          contentEncoding: base64
          pattern: ^(?:[A-Za-z0-9+/]{4})*(?:[A-Za-z0-9+/][AQgw]==|[A-Za-z0-9+/]{2}[AEIMQUYcgkosw048]=)?$
      additionalProperties: false
      oneOf:
      - properties:
          points:
            not:
              type: 'null'
        required:
        - points
      - properties:
          points_b64:
            not:
              type: 'null'
        required:
        - points_b64
      - properties:
          ply_b64:
            not:
              type: 'null'
        required:
        - ply_b64
      - properties:
          pcd_b64:
            not:
              type: 'null'
        required:
        - pcd_b64
      - properties:
          pointcloud2:
            not:
              type: 'null'
        required:
        - pointcloud2
      - properties:
          depth:
            not:
              type: 'null'
        required:
        - depth
      anyOf:
      - not:
          properties:
            normals:
              not:
                type: 'null'
          required:
          - normals
      - properties:
          points:
            not:
              type: 'null'
        required:
        - points
    CloudStats:
      type: object
      description: Points kept by each preprocessing stage.
      required:
      - input_points
      - dropped_non_finite
      - after_crop
      - table_inliers
      - after_voxel
      - points_used
      properties:
        after_crop:
          type: integer
          format: uint64
          minimum: 0
          maximum: 18446744073709551615
        after_voxel:
          type: integer
          format: uint64
          minimum: 0
          maximum: 18446744073709551615
        dropped_non_finite:
          type: integer
          format: uint64
          minimum: 0
          maximum: 18446744073709551615
        input_points:
          type: integer
          format: uint64
          minimum: 0
          maximum: 18446744073709551615
        points_used:
          type: integer
          format: uint64
          minimum: 0
          maximum: 18446744073709551615
        table_inliers:
          type: integer
          format: uint64
          minimum: 0
          maximum: 18446744073709551615
    Contact:
      type: object
      required:
      - point
      - normal
      properties:
        normal:
          type: array
          items:
            type: number
            format: double
          description: Outward unit surface normal at the point (it faces the pad).
        normal_assumed:
          type: boolean
          description: |-
            A planned grasp's contact on a surface facing away from the camera: only the object's
            silhouette was seen there, and the normal is the pad's axis, not a measured one.
        object:
          type:
          - integer
          - 'null'
          format: uint32
          minimum: 0
          maximum: 4294967295
        point:
          type: array
          items:
            type: number
            format: double
      additionalProperties: false
    Depth:
      type: object
      description: |-
        A depth image (exactly one of `png_b64`, `u16_b64`, `f32_b64`) with its pinhole (`fx`, `fy`,
        `cx`, `cy`) or its `camera_info`.
      required:
      - width
      - height
      properties:
        camera_info:
          oneOf:
          - type: 'null'
          - $ref: '#/components/schemas/CameraInfo'
        cx:
          type:
          - number
          - 'null'
          format: double
        cy:
          type:
          - number
          - 'null'
          format: double
        depth_scale:
          type:
          - number
          - 'null'
          format: double
          description: Meters per stored unit; default 0.001 for 16-bit depth and 1 for f32 (REP 118).
          exclusiveMinimum: 0.0
        f32_b64:
          type:
          - string
          - 'null'
          description: Base64 (standard alphabet, padded) of raw f32 depth, row-major (ROS `32FC1`), `step × height` bytes.
          contentEncoding: base64
          pattern: ^(?:[A-Za-z0-9+/]{4})*(?:[A-Za-z0-9+/][AQgw]==|[A-Za-z0-9+/]{2}[AEIMQUYcgkosw048]=)?$
        fx:
          type:
          - number
          - 'null'
          format: double
          exclusiveMinimum: 0.0
        fy:
          type:
          - number
          - 'null'
          format: double
          exclusiveMinimum: 0.0
        height:
          type: integer
          format: uint32
          minimum: 1
          maximum: 4294967295
        is_bigendian:
          type:
          - boolean
          - 'null'
          description: Byte order of raw samples (`u16_b64`, `f32_b64`); default false.
        png_b64:
          type:
          - string
          - 'null'
          description: Base64 (standard alphabet, padded) of a 16-bit grayscale PNG of `width` × `height`.
          contentEncoding: base64
          pattern: ^(?:[A-Za-z0-9+/]{4})*(?:[A-Za-z0-9+/][AQgw]==|[A-Za-z0-9+/]{2}[AEIMQUYcgkosw048]=)?$
        step:
          type:
          - integer
          - 'null'
          format: uint32
          description: Bytes per row of raw samples (`sensor_msgs/Image` step); default width × sample size.
          minimum: 0
          maximum: 4294967295
        u16_b64:
          type:
          - string
          - 'null'
          description: Base64 (standard alphabet, padded) of raw 16-bit unsigned depth, row-major (ROS `16UC1`), `step × height` bytes.
          contentEncoding: base64
          pattern: ^(?:[A-Za-z0-9+/]{4})*(?:[A-Za-z0-9+/][AQgw]==|[A-Za-z0-9+/]{2}[AEIMQUYcgkosw048]=)?$
        width:
          type: integer
          format: uint32
          minimum: 1
          maximum: 4294967295
      additionalProperties: false
      allOf:
      - oneOf:
        - properties:
            png_b64:
              not:
                type: 'null'
          required:
          - png_b64
        - properties:
            u16_b64:
              not:
                type: 'null'
          required:
          - u16_b64
        - properties:
            f32_b64:
              not:
                type: 'null'
          required:
          - f32_b64
      - oneOf:
        - allOf:
          - not:
              properties:
                camera_info:
                  not:
                    type: 'null'
              required:
              - camera_info
          properties:
            cx:
              type: number
            cy:
              type: number
            fx:
              type: number
            fy:
              type: number
          required:
          - fx
          - fy
          - cx
          - cy
        - allOf:
          - not:
              properties:
                fx:
                  not:
                    type: 'null'
              required:
              - fx
          - not:
              properties:
                fy:
                  not:
                    type: 'null'
              required:
              - fy
          - not:
              properties:
                cx:
                  not:
                    type: 'null'
              required:
              - cx
          - not:
              properties:
                cy:
                  not:
                    type: 'null'
              required:
              - cy
          properties:
            camera_info:
              not:
                type: 'null'
          required:
          - camera_info
      anyOf:
      - not:
          properties:
            png_b64:
              not:
                type: 'null'
          required:
          - png_b64
      - allOf:
        - not:
            properties:
              is_bigendian:
                not:
                  type: 'null'
            required:
            - is_bigendian
        - not:
            properties:
              step:
                not:
                  type: 'null'
            required:
            - step
    ErrorBody:
      type: object
      description: 'Every error response: `{"error": {"code", "message"}}`.'
      required:
      - error
      properties:
        error:
          $ref: '#/components/schemas/ErrorDetail'
    ErrorDetail:
      type: object
      required:
      - code
      - message
      properties:
        code:
          type: string
          description: Machine-readable (`empty_cloud`, `unknown_name`, `payload_too_large`, ...).
        field:
          type:
          - string
          - 'null'
          description: |-
            The request field at fault, as a dotted path (`cloud.depth.fx`, `obstacles[2].size`),
            for invalid arguments that name one (gRPC: the `google.rpc.BadRequest` field violation).
        message:
          type: string
          description: What is wrong, with the numbers.
    EvalCloudStats:
      type: object
      required:
      - input_points
      - dropped_non_finite
      - table_points
      - normals_estimated
      properties:
        dropped_non_finite:
          type: integer
          format: uint64
          minimum: 0
          maximum: 18446744073709551615
        input_points:
          type: integer
          format: uint64
          minimum: 0
          maximum: 18446744073709551615
        normals_estimated:
          type: boolean
          description: False when the cloud carried its own normals.
        table_points:
          type: integer
          format: uint64
          description: Points within 8 mm of the table plane (or below it).
          minimum: 0
          maximum: 18446744073709551615
      additionalProperties: false
    EvalMetrics:
      type: object
      description: The metrics of DESIGN.md §7 over the grasps ranked by score.
      required:
      - grasps
      - successes
      - success_rate
      - precision_at
      - ap
      - ap_per_mu
      - graspable_objects
      - effective_grasps
      properties:
        ap:
          type: number
          format: double
          description: 'GraspNet AP: mean over μ and k = 1..50 of precision@k.'
        ap_per_mu:
          type: object
          description: AP at each μ.
          additionalProperties:
            type: number
            format: double
          propertyNames:
            type: string
        coverage:
          type:
          - number
          - 'null'
          format: double
          description: 'With ground truth: fraction of ground-truth grasps with a success within 2 cm and 30°.'
        effective_grasps:
          type: object
          description: Object label → mutually distinct successful grasps on it (scenes only).
          additionalProperties:
            type: integer
            format: uint64
            minimum: 0
            maximum: 18446744073709551615
          propertyNames:
            type: string
        effective_grasps_mean:
          type:
          - number
          - 'null'
          format: double
          description: Distinct successes per graspable object (with ground truth on a scene).
        f1:
          type:
          - number
          - 'null'
          format: double
          description: Harmonic mean of precision@10 and recall.
        graspable_objects:
          type: integer
          format: uint64
          description: Objects with at least one ground-truth grasp.
          minimum: 0
          maximum: 18446744073709551615
        grasps:
          type: integer
          format: uint64
          minimum: 0
          maximum: 18446744073709551615
        pose_angle_error:
          oneOf:
          - type: 'null'
          - $ref: '#/components/schemas/AngleError'
            description: 'With ground truth: rotation to the nearest ground-truth grasp of each success.'
        precision_at:
          type: object
          description: precision@k for k = 1, 5, 10, 25, 50 (a missing grasp counts as a failure).
          additionalProperties:
            type: number
            format: double
          propertyNames:
            type: string
        recall:
          type:
          - number
          - 'null'
          format: double
          description: 'With ground truth on a scene: fraction of graspable objects with a success.'
        success_rate:
          type: number
          format: double
        successes:
          type: integer
          format: uint64
          minimum: 0
          maximum: 18446744073709551615
      additionalProperties: false
    EvalObject:
      type: object
      description: 'One object: exactly one of `mesh`, `object_id`, `shape`; and its pose.'
      required:
      - pose
      properties:
        label:
          type:
          - integer
          - 'null'
          format: uint32
          description: Unique, ≥ 1; default the object's 1-based position.
          minimum: 1
          maximum: 4294967295
        mesh:
          oneOf:
          - type: 'null'
          - $ref: '#/components/schemas/Mesh'
        name:
          type:
          - string
          - 'null'
          description: Default the object id, or the shape kind and label (`box_2`).
        object_id:
          type:
          - string
          - 'null'
          description: An object of the server's library (`models/objects/<id>.json`); unknown ids are a 404.
        pose:
          type: array
          items:
            type: number
            format: double
          description: Maps the object's coordinates into the request's frame, 16 row-major numbers.
          maxItems: 16
          minItems: 16
        shape:
          oneOf:
          - type: 'null'
          - $ref: '#/components/schemas/Shape'
            description: A shape as scene files write it.
      additionalProperties: false
      oneOf:
      - properties:
          mesh:
            not:
              type: 'null'
        required:
        - mesh
      - properties:
          object_id:
            not:
              type: 'null'
        required:
        - object_id
      - properties:
          shape:
            not:
              type: 'null'
        required:
        - shape
    EvalScene:
      type: object
      required:
      - objects
      properties:
        objects:
          type: array
          items:
            $ref: '#/components/schemas/EvalObject'
          maxItems: 64
        table:
          oneOf:
          - type: 'null'
          - $ref: '#/components/schemas/Plane'
            description: |-
              The table top n·p + d = 0, n towards the objects (normalized if not unit); omitted: no
              table.
      additionalProperties: false
    EvaluateRequest:
      type: object
      description: '`/evaluate` request: grasps and exactly one of `scene` (known shapes) or `cloud`.'
      required:
      - grasps
      properties:
        cloud:
          oneOf:
          - type: 'null'
          - $ref: '#/components/schemas/Cloud'
            description: An observed cloud, when the shapes are unknown (every encoding of `/plan`).
        friction_threshold:
          type:
          - number
          - 'null'
          format: double
          description: Success needs force closure at this friction coefficient; default 0.8 (DESIGN.md §7).
          exclusiveMinimum: 0.0
          maximum: 10.0
        grasps:
          type: array
          items:
            $ref: '#/components/schemas/GraspInput'
          description: Ranked by `score` for the metrics; verdicts come back in this order. May be empty.
          maxItems: 10000
        gripper:
          oneOf:
          - type: 'null'
          - $ref: '#/components/schemas/Gripper'
            description: Overrides of the default gripper, as in `/plan`.
        ground_truth:
          type: array
          items:
            $ref: '#/components/schemas/GroundTruthGrasp'
          description: 'Ground-truth grasps: enable recall, F1, coverage and the pose angle error.'
          maxItems: 100000
        scene:
          oneOf:
          - type: 'null'
          - $ref: '#/components/schemas/EvalScene'
        table:
          oneOf:
          - type: 'null'
          - $ref: '#/components/schemas/Plane'
            description: |-
              With `cloud` only: its table plane (points within 8 mm of it are the table). With a
              scene, the table is `scene.table`.
      additionalProperties: false
      oneOf:
      - properties:
          scene:
            not:
              type: 'null'
        required:
        - scene
      - properties:
          cloud:
            not:
              type: 'null'
        required:
        - cloud
      anyOf:
      - not:
          properties:
            table:
              not:
                type: 'null'
          required:
          - table
      - not:
          properties:
            scene:
              not:
                type: 'null'
          required:
          - scene
      allOf:
      - anyOf:
        - not:
            properties:
              scene:
                not:
                  type: 'null'
            required:
            - scene
        - properties:
            ground_truth:
              maxItems: 0
        - properties:
            scene:
              properties:
                objects:
                  minItems: 1
    EvaluateResponse:
      type: object
      description: '`/evaluate` response.'
      required:
      - verdicts
      - metrics
      - objects
      - timings_ms
      properties:
        cloud:
          oneOf:
          - type: 'null'
          - $ref: '#/components/schemas/EvalCloudStats'
            description: For a cloud evaluation.
        metrics:
          $ref: '#/components/schemas/EvalMetrics'
        objects:
          type: array
          items:
            $ref: '#/components/schemas/EvaluatedObject'
          description: The scene's objects and their labels (empty for a cloud).
        table:
          oneOf:
          - type: 'null'
          - $ref: '#/components/schemas/Plane'
            description: The table plane used, if any.
        timings_ms:
          type: object
          description: Milliseconds per stage, in execution order.
          additionalProperties:
            type: number
            format: double
          propertyNames:
            type: string
        verdicts:
          type: array
          items:
            $ref: '#/components/schemas/Verdict'
          description: One per request grasp, in request order.
      additionalProperties: false
    EvaluatedObject:
      type: object
      required:
      - label
      - name
      - kind
      properties:
        kind:
          type: string
          description: The object's shape.
          enum:
          - box
          - cylinder
          - sphere
          - capsule
          - mesh
        label:
          type: integer
          format: uint32
          minimum: 0
          maximum: 4294967295
        name:
          type: string
      additionalProperties: false
    Grasp:
      type: object
      required:
      - pose
      - position
      - orientation_wxyz
      - width
      - score
      - base_point
      - id
      - pre_grasp_approach
      - post_grasp_retreat
      properties:
        base_point:
          type: array
          items:
            type: number
            format: double
          description: Center of the palm face (the paper's grasp base point).
          maxItems: 3
          minItems: 3
        contacts:
          type: array
          items:
            $ref: '#/components/schemas/Contact'
          description: |-
            What the left (x = −w/2) and right pad touch in the cloud; absent when no contact was
            computed.
        duration_s:
          type:
          - number
          - 'null'
          format: double
          description: Duration of that trajectory (s).
        energy_j:
          type:
          - number
          - 'null'
          format: double
          description: Energy of eq. 3.2 over start → pre-grasp → grasp → close (J).
        id:
          type: integer
          format: uint32
          description: 'Stable within the response: the grasp''s rank, 0 for the best.'
          minimum: 0
          maximum: 4294967295
        joints:
          type:
          - array
          - 'null'
          items:
            type: number
            format: double
          description: The UR5's joint solution for the grasp (rad); null when no robot check ran.
          maxItems: 6
          minItems: 6
        orientation_wxyz:
          type: array
          items:
            type: number
            format: double
          maxItems: 4
          minItems: 4
        peak_torque_nm:
          type:
          - array
          - 'null'
          items:
            type: number
            format: double
          description: Peak |torque| per joint along it (N·m).
          maxItems: 6
          minItems: 6
        pose:
          type: array
          items:
            type: number
            format: double
          description: TCP pose in the cloud's frame, 16 row-major numbers (+z approach, +x closing).
          maxItems: 16
          minItems: 16
        pose_in_base:
          type:
          - array
          - 'null'
          items:
            type: number
            format: double
          description: |-
            The TCP pose in the robot base frame (`base_frame_id`), 16 row-major numbers; absent when
            no robot check ran.
          maxItems: 16
          minItems: 16
        position:
          type: array
          items:
            type: number
            format: double
          maxItems: 3
          minItems: 3
        post_grasp_retreat:
          $ref: '#/components/schemas/GripperTranslation'
          description: |-
            After closing: along the task's force direction for a functional task, up (away from the
            table) for a pick.
        pre_grasp_approach:
          $ref: '#/components/schemas/GripperTranslation'
          description: From the pre-grasp (the robot check plans through it) along the gripper's +z.
        score:
          type: number
          format: double
          description: In [0, 1].
        task:
          oneOf:
          - type: 'null'
          - $ref: '#/components/schemas/GraspTask'
            description: How the grasp meets the task (eq. 2.13); null for pick.
        trajectory:
          oneOf:
          - type: 'null'
          - $ref: '#/components/schemas/Trajectory'
            description: That trajectory, present only when the request set `robot.return_trajectory`.
        width:
          type: number
          format: double
          description: Opening between the pads (m).
    GraspInput:
      type: object
      description: 'A grasp to score: TCP pose (16 row-major numbers, +z approach, +x closing), width, score.'
      required:
      - pose
      - width
      - score
      properties:
        pose:
          type: array
          items:
            type: number
            format: double
          maxItems: 16
          minItems: 16
        score:
          type: number
          format: double
        width:
          type: number
          format: double
          minimum: 0.0
      additionalProperties: false
    GraspTask:
      type: object
      description: How a returned grasp meets the task (eq. 2.13).
      required:
      - force_angle_deg
      - lever_arm_m
      - torque_nm
      - feasibility
      properties:
        feasibility:
          type: number
          format: double
          description: 1 at the task's direction, falling linearly to 0 at θ_max.
        force_angle_deg:
          type: number
          format: double
          description: Angle between the grasp's force direction and the task's (degrees).
        lever_arm_m:
          type: number
          format: double
          description: Distance from the grasp to the task's rotation axis (m); 0 without an axis.
        torque_nm:
          type: number
          format: double
          description: τ = F·R (N·m).
    Gripper:
      type: object
      description: Overrides of the default gripper geometry (m, kg; DESIGN.md §2); omitted fields keep it.
      properties:
        finger_depth:
          type:
          - number
          - 'null'
          format: double
          exclusiveMinimum: 0.0
          maximum: 1.0
        finger_length:
          type:
          - number
          - 'null'
          format: double
          exclusiveMinimum: 0.0
          maximum: 1.0
        finger_thickness:
          type:
          - number
          - 'null'
          format: double
          exclusiveMinimum: 0.0
          maximum: 1.0
        finger_tip_z:
          type:
          - number
          - 'null'
          format: double
          maximum: 1.0
          minimum: -1.0
        mass:
          type:
          - number
          - 'null'
          format: double
          exclusiveMinimum: 0.0
          maximum: 50.0
        max_width:
          type:
          - number
          - 'null'
          format: double
          exclusiveMinimum: 0.0
          maximum: 1.0
        palm_thickness:
          type:
          - number
          - 'null'
          format: double
          exclusiveMinimum: 0.0
          maximum: 1.0
      additionalProperties: false
    GripperTranslation:
      type: object
      description: |-
        A straight gripper motion (moveit_msgs/GripperTranslation): along `direction` (unit, in the
        cloud's frame) for `desired_distance_m`, and never less than `min_distance_m`.
      required:
      - direction
      - desired_distance_m
      - min_distance_m
      properties:
        desired_distance_m:
          type: number
          format: double
        direction:
          type: array
          items:
            type: number
            format: double
          maxItems: 3
          minItems: 3
        min_distance_m:
          type: number
          format: double
    GroundTruthGrasp:
      type: object
      required:
      - pose
      - width
      - score
      properties:
        object:
          type:
          - integer
          - 'null'
          format: uint32
          description: Label of the object it holds; may be omitted when the scene has one object.
          minimum: 0
          maximum: 4294967295
        pose:
          type: array
          items:
            type: number
            format: double
          maxItems: 16
          minItems: 16
        score:
          type: number
          format: double
        width:
          type: number
          format: double
          minimum: 0.0
      additionalProperties: false
    Header:
      type: object
      description: Where and when the cloud was taken; the grasp poses are in this frame.
      properties:
        frame_id:
          type: string
          description: The cloud's frame, e.g. the camera's optical frame; at most 256 bytes.
          maxLength: 256
        stamp:
          oneOf:
          - type: 'null'
          - $ref: '#/components/schemas/Stamp'
      additionalProperties: false
    Hypothesis:
      type: object
      required:
      - pose
      - score
      - votes
      properties:
        pose:
          type: array
          items:
            type: number
            format: double
        score:
          type: integer
          format: uint64
          minimum: 0
          maximum: 18446744073709551615
        votes:
          type: integer
          format: uint64
          minimum: 0
          maximum: 18446744073709551615
    Mesh:
      type: object
      description: A closed triangle mesh with outward (counter-clockwise from outside) faces, meters.
      required:
      - vertices
      - faces
      properties:
        faces:
          type: array
          items:
            type: array
            items:
              type: integer
              format: uint32
              minimum: 0
              maximum: 4294967295
            maxItems: 3
            minItems: 3
          minItems: 1
        vertices:
          type: array
          items:
            type: array
            items:
              type: number
              format: double
            maxItems: 3
            minItems: 3
      additionalProperties: false
    Model:
      type: object
      required:
      - name
      - version
      - params
      - fallback
      properties:
        fallback:
          type: boolean
          description: |-
            True when `planner: network` was asked for and the geometric planner answered because no
            network is loaded.
        name:
          type: string
        params:
          type: integer
          format: uint64
          description: Learned parameters (0 for the geometric planner).
          minimum: 0
          maximum: 18446744073709551615
        version:
          type: string
    Obstacle:
      type: object
      description: 'An oriented box to keep clear of: center pose (16 row-major numbers), full edge lengths (m).'
      required:
      - pose
      - size
      properties:
        pose:
          type: array
          items:
            type: number
            format: double
          maxItems: 16
          minItems: 16
        size:
          type: array
          items:
            type: number
            format: double
            minimum: 1e-323
          maxItems: 3
          minItems: 3
      additionalProperties: false
    PlanRegistration:
      type: object
      description: The registration a functional plan ran (trusted or not).
      required:
      - model_id
      - fitness
      - rmse
      - iterations
      - converged
      properties:
        converged:
          type: boolean
        fitness:
          type: number
          format: double
          description: |-
            Fraction of the camera-facing model points within 8 mm of the scene; below 1/3 no task
            frame is placed.
        iterations:
          type: integer
          format: uint64
          minimum: 0
          maximum: 18446744073709551615
        model_id:
          type: string
        rmse:
          type: number
          format: double
    PlanRequest:
      type: object
      description: '`/plan` request.'
      required:
      - cloud
      properties:
        clearance:
          type:
          - number
          - 'null'
          format: double
          description: Minimum gripper–obstacle clearance ε of eq. 2.12 (m); default 0.005.
          maximum: 0.1
          minimum: 0.0
        cloud:
          $ref: '#/components/schemas/Cloud'
        gripper:
          oneOf:
          - type: 'null'
          - $ref: '#/components/schemas/Gripper'
        header:
          oneOf:
          - type: 'null'
          - $ref: '#/components/schemas/Header'
            description: The cloud's frame and time, echoed in the response.
        max_grasps:
          type:
          - integer
          - 'null'
          format: int32
          description: Default 10.
          maximum: 100
          minimum: 1
        num_points:
          type:
          - integer
          - 'null'
          format: int32
          description: Points kept by farthest point sampling; default 1024. The network planner runs on [512, 720, 1024] only.
          maximum: 8192
          minimum: 64
        obstacles:
          type: array
          items:
            $ref: '#/components/schemas/Obstacle'
          maxItems: 256
        planner:
          type: string
          description: 'How candidates are made; default `auto`: the network for `pick`, the geometric planner for a functional task.'
          enum:
          - auto
          - network
          - geometric
        prefer_low_energy:
          type:
          - boolean
          - 'null'
          description: |-
            Energy as the ranking's tie-breaker: among returned grasps whose scores are within 0.05
            of the best remaining one, lower `energy_j` first (README "API"); default false.
        return_rejected:
          type:
          - boolean
          - 'null'
          description: Return the rejected candidates (`rejected_grasps`), at most 16 per reason; default false.
        robot:
          oneOf:
          - type: 'null'
          - $ref: '#/components/schemas/Robot'
        seed:
          type:
          - integer
          - 'null'
          format: uint64
          description: Default 0.
          minimum: 0
          maximum: 18446744073709551615
        table:
          oneOf:
          - type: 'null'
          - $ref: '#/components/schemas/Plane'
            description: The table plane when known; otherwise it is estimated.
        task:
          oneOf:
          - type: 'null'
          - $ref: '#/components/schemas/Task'
            description: 'Default `{"kind": "pick"}`.'
        viewpoint:
          type:
          - array
          - 'null'
          items:
            type: number
            format: double
          description: Camera center in the cloud's frame; default the origin.
          maxItems: 3
          minItems: 3
        workspace:
          oneOf:
          - type: 'null'
          - $ref: '#/components/schemas/Workspace'
            description: Points outside this box are dropped first.
      additionalProperties: false
      anyOf:
      - not:
          properties:
            num_points:
              not:
                type: 'null'
          required:
          - num_points
      - properties:
          num_points:
            enum:
            - 512
            - 720
            - 1024
      - properties:
          planner:
            const: geometric
        required:
        - planner
      - properties:
          planner:
            enum:
            - auto
            - null
          task:
            properties:
              kind:
                not:
                  const: pick
            required:
            - kind
            type: object
        required:
        - task
    PlanResponse:
      type: object
      description: '`/plan` response.'
      required:
      - grasps
      - rejected
      - candidates
      - cloud
      - timings_ms
      - model
      properties:
        base_frame_id:
          type:
          - string
          - 'null'
          description: The frame of the grasps' `pose_in_base`; absent when no robot check ran.
        candidates:
          type: integer
          format: uint64
          description: Candidates generated before filtering.
          minimum: 0
          maximum: 18446744073709551615
        cloud:
          $ref: '#/components/schemas/CloudStats'
        grasps:
          type: array
          items:
            $ref: '#/components/schemas/Grasp'
          description: Best first.
        header:
          oneOf:
          - type: 'null'
          - $ref: '#/components/schemas/Header'
            description: The request's header, echoed (the grasp poses are in its frame); absent when it had none.
        model:
          $ref: '#/components/schemas/Model'
        no_task_frame_reason:
          type:
          - string
          - 'null'
          description: Why a functional task has no `task_frame` (then `grasps` is empty); null otherwise.
        object_pose:
          type:
          - array
          - 'null'
          items:
            type: number
            format: double
          description: The registered model → cloud pose (16 row-major numbers) when registration ran.
          maxItems: 16
          minItems: 16
        registration:
          oneOf:
          - type: 'null'
          - $ref: '#/components/schemas/PlanRegistration'
            description: The registration's fitness and RMSE when it ran (trusted or not).
        rejected:
          type: object
          description: 'Rejected candidates by reason: every reason, zeros included.'
          required:
          - collision_cloud
          - collision_table
          - collision_obstacle
          - collision_hidden
          - collision_model
          - no_contact
          - too_wide
          - contact_normal
          - not_antipodal
          - task_direction
          - task_torque
          - task_part
          - duplicate
          - unreachable
          - below_top_k
          properties:
            below_top_k:
              type: integer
              format: uint64
              minimum: 0
              maximum: 18446744073709551615
            collision_cloud:
              type: integer
              format: uint64
              minimum: 0
              maximum: 18446744073709551615
            collision_hidden:
              type: integer
              format: uint64
              minimum: 0
              maximum: 18446744073709551615
            collision_model:
              type: integer
              format: uint64
              minimum: 0
              maximum: 18446744073709551615
            collision_obstacle:
              type: integer
              format: uint64
              minimum: 0
              maximum: 18446744073709551615
            collision_table:
              type: integer
              format: uint64
              minimum: 0
              maximum: 18446744073709551615
            contact_normal:
              type: integer
              format: uint64
              minimum: 0
              maximum: 18446744073709551615
            duplicate:
              type: integer
              format: uint64
              minimum: 0
              maximum: 18446744073709551615
            no_contact:
              type: integer
              format: uint64
              minimum: 0
              maximum: 18446744073709551615
            not_antipodal:
              type: integer
              format: uint64
              minimum: 0
              maximum: 18446744073709551615
            task_direction:
              type: integer
              format: uint64
              minimum: 0
              maximum: 18446744073709551615
            task_part:
              type: integer
              format: uint64
              minimum: 0
              maximum: 18446744073709551615
            task_torque:
              type: integer
              format: uint64
              minimum: 0
              maximum: 18446744073709551615
            too_wide:
              type: integer
              format: uint64
              minimum: 0
              maximum: 18446744073709551615
            unreachable:
              type: integer
              format: uint64
              minimum: 0
              maximum: 18446744073709551615
        rejected_grasps:
          type: array
          items:
            $ref: '#/components/schemas/RejectedGrasp'
          description: The rejected candidates with their reasons, when the request set `return_rejected`.
        table:
          oneOf:
          - type: 'null'
          - $ref: '#/components/schemas/Plane'
            description: The table plane the scene constraints used, if one was found or given.
        task_frame:
          oneOf:
          - type: 'null'
          - $ref: '#/components/schemas/PlanTaskFrame'
            description: The task frame used (functional tasks); null for pick and when none could be placed.
        timings_ms:
          type: object
          description: Milliseconds per stage, in execution order.
          additionalProperties:
            type: number
            format: double
          propertyNames:
            type: string
    PlanTaskFrame:
      type: object
      description: The task frame a plan used, in the cloud's frame.
      required:
      - origin
      - force_direction
      - source
      properties:
        force_direction:
          type: array
          items:
            type: number
            format: double
        origin:
          type: array
          items:
            type: number
            format: double
        rotation_axis:
          type:
          - array
          - 'null'
          items:
            type: number
            format: double
          description: Null for a task without a rotation axis.
          maxItems: 3
          minItems: 3
        source:
          type: string
          description: '`registration` (the registered model''s frame) or `request` (the request''s `frame`).'
          enum:
          - request
          - registration
    Plane:
      type: object
      description: The plane n·p + d = 0, n pointing to the side the objects stand on.
      required:
      - normal
      - d
      properties:
        d:
          type: number
          format: double
          maximum: 1000000.0
          minimum: -1000000.0
        normal:
          type: array
          items:
            type: number
            format: double
          maxItems: 3
          minItems: 3
          description: Any length; some component beyond 1e-9 in size (not the zero vector).
          not:
            items:
              maximum: 1e-9
              minimum: -1e-9
      additionalProperties: false
    PointCloud2:
      type: object
      description: |-
        A ROS `sensor_msgs/PointCloud2` (the message's fields, `data` as base64): x, y, z of any
        datatype at any offset, other fields skipped, NaN holes of an organized cloud dropped.
      required:
      - fields
      - width
      - height
      - point_step
      - row_step
      - data_b64
      properties:
        data_b64:
          type: string
          description: Base64 (standard alphabet, padded) of `row_step × height` bytes.
          contentEncoding: base64
          pattern: ^(?:[A-Za-z0-9+/]{4})*(?:[A-Za-z0-9+/][AQgw]==|[A-Za-z0-9+/]{2}[AEIMQUYcgkosw048]=)?$
        fields:
          type: array
          items:
            $ref: '#/components/schemas/PointField'
        height:
          type: integer
          format: uint32
          minimum: 0
          maximum: 4294967295
        is_bigendian:
          type: boolean
        is_dense:
          type: boolean
        point_step:
          type: integer
          format: uint32
          minimum: 0
          maximum: 4294967295
        row_step:
          type: integer
          format: uint32
          minimum: 0
          maximum: 4294967295
        width:
          type: integer
          format: uint32
          minimum: 0
          maximum: 4294967295
      additionalProperties: false
    PointField:
      type: object
      description: A `sensor_msgs/PointField`.
      required:
      - name
      - offset
      - datatype
      properties:
        count:
          type: integer
          format: uint32
          minimum: 0
          maximum: 4294967295
        datatype:
          type: integer
          format: int32
          description: |-
            INT8 = 1, UINT8 = 2, INT16 = 3, UINT16 = 4, INT32 = 5, UINT32 = 6, FLOAT32 = 7,
            FLOAT64 = 8.
          maximum: 8
          minimum: 1
        name:
          type: string
        offset:
          type: integer
          format: uint32
          minimum: 0
          maximum: 4294967295
      additionalProperties: false
    RegisterRequest:
      type: object
      description: '`/register` request: exactly one of `model_id` and `model_cloud`.'
      required:
      - cloud
      properties:
        cloud:
          $ref: '#/components/schemas/Cloud'
          description: The scene, in the camera frame.
        icp_convergence:
          type:
          - number
          - 'null'
          format: double
          description: ε of the ICP stop on the mean squared error (m²); default 1e-9.
        icp_max_iterations:
          type:
          - integer
          - 'null'
          format: uint32
          description: K, ICP steps per pass; default 50, at most 1000.
          minimum: 1
          maximum: 1000
        init_pose:
          type:
          - array
          - 'null'
          items:
            type: number
            format: double
          description: T_init, model → scene, 16 row-major numbers.
          maxItems: 16
          minItems: 16
        matching_epsilon:
          type:
          - number
          - 'null'
          format: double
          description: Matching tolerance coefficient of eq. 2.9; default 0.6.
        model_cloud:
          oneOf:
          - type: 'null'
          - $ref: '#/components/schemas/Cloud'
            description: |-
              An inline model in its own frame, in any cloud encoding (`points` may carry `normals`,
              outward, one per point; otherwise they are estimated).
          description: An inline model in its own frame, in any cloud encoding (`points` may carry `normals`, outward, one per point; otherwise they are estimated); at most 100000 points, with an extent and at least 8 points 0.7 mm apart.
        model_id:
          type:
          - string
          - 'null'
          description: |-
            A library model: `door_handle` (alias `door_lever`), `drawer_pull`, `kettle_handle`
            (alias `kettle`).
        no_table:
          type: boolean
          description: 'The scene is the object alone: no table removal, no upright prior.'
        no_upright:
          type: boolean
          description: Drop the upright prior (the model's up along the table normal).
        seed:
          type:
          - integer
          - 'null'
          format: uint64
          minimum: 0
          maximum: 18446744073709551615
        table:
          oneOf:
          - type: 'null'
          - $ref: '#/components/schemas/Plane'
            description: The table plane (n·p + d = 0) when known; otherwise estimated, unless `no_table`.
      additionalProperties: false
      oneOf:
      - properties:
          model_id:
            not:
              type: 'null'
        required:
        - model_id
      - properties:
          model_cloud:
            not:
              type: 'null'
        required:
        - model_cloud
      anyOf:
      - not:
          properties:
            table:
              not:
                type: 'null'
          required:
          - table
      - properties:
          no_table:
            const: false
    RegisterResponse:
      type: object
      required:
      - model_id
      - pose
      - fitness
      - rmse
      - iterations
      - converged
      - hypotheses
      - scene_points
      - timings_ms
      properties:
        converged:
          type: boolean
        fitness:
          type: number
          format: double
          description: Fraction of the camera-facing model points within the final ICP gate (8 mm) of the scene.
        hypotheses:
          type: array
          items:
            $ref: '#/components/schemas/Hypothesis'
          description: PPF hypotheses, best eq. 2.9 score first.
        iterations:
          type: integer
          format: uint64
          minimum: 0
          maximum: 18446744073709551615
        model_id:
          type: string
        pose:
          type: array
          items:
            type: number
            format: double
          description: Model → scene, 16 row-major numbers.
        rmse:
          type: number
          format: double
        scene_points:
          type: integer
          format: uint64
          description: Scene points left for registration after the table and speckle removal.
          minimum: 0
          maximum: 18446744073709551615
        task_frame:
          oneOf:
          - type: 'null'
          - $ref: '#/components/schemas/TaskFrame'
            description: The model's task frame in the scene frame, for library models with one.
        timings_ms:
          type: object
          description: Milliseconds per stage, in execution order.
          additionalProperties:
            type: number
            format: double
          propertyNames:
            type: string
    RejectedGrasp:
      type: object
      description: A candidate a filter dropped (`return_rejected`).
      required:
      - pose
      - width
      - score
      - reason
      properties:
        pose:
          type: array
          items:
            type: number
            format: double
          maxItems: 16
          minItems: 16
        reason:
          type: string
          description: Why the candidate was dropped (one of the keys of `rejected`).
          enum:
          - collision_cloud
          - collision_table
          - collision_obstacle
          - collision_hidden
          - collision_model
          - no_contact
          - too_wide
          - contact_normal
          - not_antipodal
          - task_direction
          - task_torque
          - task_part
          - duplicate
          - unreachable
          - below_top_k
        score:
          type: number
          format: double
        width:
          type: number
          format: double
    Robot:
      type: object
      description: The UR5 every returned grasp must be reachable by (DESIGN.md §3); omitted fields keep defaults.
      properties:
        base_frame_id:
          type:
          - string
          - 'null'
          description: |-
            The name of the frame `camera_to_base` maps into; default `base_link`
            (ur_description's).
          maxLength: 256
        camera_to_base:
          type:
          - array
          - 'null'
          items:
            type: number
            format: double
          description: |-
            Maps camera-frame points to the robot base frame, 16 row-major numbers; default the
            camera 0.75 m above (0.45, 0) looking straight down.
          maxItems: 16
          minItems: 16
        enabled:
          type:
          - boolean
          - 'null'
          description: |-
            Check the robot at all; default true. False: no reachability filter, and no joints,
            energy, trajectory or `pose_in_base` on the grasps (a cell whose own planner moves the
            arm).
        joint_state:
          type:
          - array
          - 'null'
          items:
            type: number
            format: double
          description: |-
            Current joints (rad); default the standby pose (π, −π/2, π/2, −π/2, −π/2, 0), the tool
            down over the default camera's workspace.
          maxItems: 6
          minItems: 6
          prefixItems:
          - maximum: 6.283185307179586
            minimum: -6.283185307179586
            type: number
          - maximum: 6.283185307179586
            minimum: -6.283185307179586
            type: number
          - maximum: 6.283185307179586
            minimum: -6.283185307179586
            type: number
          - maximum: 6.283185307179586
            minimum: -6.283185307179586
            type: number
          - maximum: 6.283185307179586
            minimum: -6.283185307179586
            type: number
          - maximum: 6.283185307179586
            minimum: -6.283185307179586
            type: number
        return_trajectory:
          type:
          - boolean
          - 'null'
          description: Return each grasp's sampled trajectory (`grasps[].trajectory`); default false.
        tcp_offset:
          type:
          - number
          - 'null'
          format: double
          description: Flange-to-TCP distance along the flange z axis (m), in (0, 0.5]; default 0.145.
          exclusiveMinimum: 0.0
          maximum: 0.5
        trajectory_rate_hz:
          type:
          - number
          - 'null'
          format: double
          description: 'Its sample rate (Hz), in [1, 1000]; default 100. Only with `return_trajectory: true`, and `trajectory_rate_hz × max_grasps` ≤ 5000.'
          maximum: 1000.0
          minimum: 1.0
      additionalProperties: false
      anyOf:
      - not:
          properties:
            trajectory_rate_hz:
              not:
                type: 'null'
          required:
          - trajectory_rate_hz
      - properties:
          return_trajectory:
            const: true
        required:
        - return_trajectory
    Shape:
      oneOf:
      - type: object
        required:
        - half_extents
        - kind
        properties:
          half_extents:
            type: array
            items:
              type: number
              format: double
              exclusiveMinimum: 0.0
              maximum: 1.0
            maxItems: 3
            minItems: 3
          kind:
            type: string
            enum:
            - box
        additionalProperties: false
      - type: object
        required:
        - radius
        - half_height
        - kind
        properties:
          half_height:
            type: number
            format: double
            exclusiveMinimum: 0.0
            maximum: 1.0
          kind:
            type: string
            enum:
            - cylinder
          radius:
            type: number
            format: double
            exclusiveMinimum: 0.0
            maximum: 1.0
        additionalProperties: false
      - type: object
        required:
        - radius
        - kind
        properties:
          kind:
            type: string
            enum:
            - sphere
          radius:
            type: number
            format: double
            exclusiveMinimum: 0.0
            maximum: 1.0
        additionalProperties: false
      - type: object
        required:
        - radius
        - half_height
        - kind
        properties:
          half_height:
            type: number
            format: double
            exclusiveMinimum: 0.0
            maximum: 1.0
          kind:
            type: string
            enum:
            - capsule
          radius:
            type: number
            format: double
            exclusiveMinimum: 0.0
            maximum: 1.0
        additionalProperties: false
      - type: object
        required:
        - vertices
        - faces
        - kind
        properties:
          faces:
            type: array
            items:
              type: array
              items:
                type: integer
                format: uint32
                minimum: 0
                maximum: 4294967295
              maxItems: 3
              minItems: 3
            minItems: 1
          kind:
            type: string
            enum:
            - mesh
          vertices:
            type: array
            items:
              type: array
              items:
                type: number
                format: double
              maxItems: 3
              minItems: 3
        additionalProperties: false
      description: Dimensions in meters; cylinder and capsule axes run along the object's local y axis.
    Stamp:
      type: object
      description: 'A time as ROS 2''s builtin_interfaces/Time: seconds and nanoseconds since the epoch.'
      required:
      - sec
      - nanosec
      properties:
        nanosec:
          type: integer
          format: uint32
          description: In [0, 999999999].
          maximum: 999999999
          minimum: 0
        sec:
          type: integer
          format: int64
          maximum: 9223372036854775807
          minimum: -9223372036854775808
      additionalProperties: false
    Status:
      type: object
      description: '`/healthz` and `/readyz` when all is well.'
      required:
      - status
      properties:
        status:
          type: string
          description: '`ok` or `ready`.'
    Task:
      type: object
      description: |-
        What the grasps are for. Only `kind` is required; the other fields override the kind's
        eq. 2.13 parameters (README "Tasks").
      required:
      - kind
      properties:
        applied_force_n:
          type:
          - number
          - 'null'
          format: double
          description: F of τ = F·R (N, > 0); default 22.2 (kettle_handle 15).
          exclusiveMinimum: 0.0
        force_axis:
          type: string
          description: The gripper axis carrying the force; default the kind's (door_handle closing, kettle_handle pads, drawer_pull retract); custom needs one.
          enum:
          - closing
          - pads
          - retract
        frame:
          oneOf:
          - type: 'null'
          - $ref: '#/components/schemas/TaskFrameInput'
            description: An explicit task frame in the cloud's frame; registration is skipped when given.
        kind:
          type: string
          description: What the grasps are for; `door`, `kettle` and `drawer` name the functional kinds too.
          enum:
          - pick
          - door_handle
          - kettle_handle
          - drawer_pull
          - custom
          - door
          - drawer
          - kettle
        model_id:
          type:
          - string
          - 'null'
          description: |-
            The object model registered for the task frame and part labels (`door_lever`,
            `drawer_pull`, `kettle`, or the task names); default: the kind's (custom: none).
        tau_min_nm:
          type:
          - number
          - 'null'
          format: double
          description: |-
            Smallest torque about the rotation axis, τ = F·R (N·m, ≥ 0); default door_handle 1,
            the others 0.
          minimum: 0.0
        theta_max_deg:
          type:
          - number
          - 'null'
          format: double
          description: |-
            Largest angle between the grasp's force direction and the task's (degrees, (0, 90]);
            default 30.
          exclusiveMinimum: 0.0
          maximum: 90.0
      additionalProperties: false
      allOf:
      - anyOf:
        - properties:
            kind:
              not:
                const: pick
        - allOf:
          - not:
              properties:
                model_id:
                  not:
                    type: 'null'
              required:
              - model_id
          - not:
              properties:
                theta_max_deg:
                  not:
                    type: 'null'
              required:
              - theta_max_deg
          - not:
              properties:
                tau_min_nm:
                  not:
                    type: 'null'
              required:
              - tau_min_nm
          - not:
              properties:
                applied_force_n:
                  not:
                    type: 'null'
              required:
              - applied_force_n
          - not:
              properties:
                force_axis:
                  not:
                    type: 'null'
              required:
              - force_axis
          - not:
              properties:
                frame:
                  not:
                    type: 'null'
              required:
              - frame
      - anyOf:
        - properties:
            kind:
              not:
                const: custom
        - allOf:
          - properties:
              force_axis:
                not:
                  type: 'null'
            required:
            - force_axis
          - anyOf:
            - properties:
                frame:
                  not:
                    type: 'null'
              required:
              - frame
            - properties:
                model_id:
                  not:
                    type: 'null'
              required:
              - model_id
    TaskFrame:
      type: object
      required:
      - origin
      - force_direction
      properties:
        force_direction:
          type: array
          items:
            type: number
            format: double
        origin:
          type: array
          items:
            type: number
            format: double
        rotation_axis:
          type:
          - array
          - 'null'
          items:
            type: number
            format: double
          maxItems: 3
          minItems: 3
    TaskFrameInput:
      type: object
      description: A task frame in the cloud's frame (m; directions need not be unit, but nonzero).
      required:
      - origin
      - force_direction
      properties:
        force_direction:
          type: array
          items:
            type: number
            format: double
          description: The direction the grasp must push or pull in.
          maxItems: 3
          minItems: 3
          not:
            items:
              maximum: 1e-9
              minimum: -1e-9
            type: array
        origin:
          type: array
          items:
            type: number
            format: double
          maxItems: 3
          minItems: 3
        rotation_axis:
          type:
          - array
          - 'null'
          items:
            type: number
            format: double
          description: The axis the part turns about; null or absent for a translation.
          maxItems: 3
          minItems: 3
          not:
            items:
              maximum: 1e-9
              minimum: -1e-9
            type: array
      additionalProperties: false
    Trajectory:
      type: object
      description: |-
        Samples of the 1 kHz trajectory the energy is computed on: the first is the request's
        `joint_state`, the last the grasp's `joints`, and every segment boundary is one of them.
      required:
      - sample_rate_hz
      - times_s
      - positions
      - velocities
      - segments
      properties:
        positions:
          type: array
          items:
            type: array
            items:
              type: number
              format: double
          description: Joint positions per sample (rad).
        sample_rate_hz:
          type: number
          format: double
          description: The requested rate (Hz); samples are 1/rate apart except next to segment boundaries.
        segments:
          type: array
          items:
            $ref: '#/components/schemas/TrajectorySegment'
          description: '`to_pre_grasp`, `approach`, `close`, in this order.'
        times_s:
          type: array
          items:
            type: number
            format: double
          description: Time of each sample from the start (s).
        velocities:
          type: array
          items:
            type: array
            items:
              type: number
              format: double
          description: Joint velocities per sample (rad/s).
    TrajectorySegment:
      type: object
      description: |-
        One part of a trajectory; `first_sample` and `last_sample` index its samples (both included;
        a segment's `last_sample` is the next one's `first_sample`).
      required:
      - kind
      - start_s
      - end_s
      - first_sample
      - last_sample
      properties:
        end_s:
          type: number
          format: double
        first_sample:
          type: integer
          format: uint32
          minimum: 0
          maximum: 4294967295
        kind:
          type: string
          description: The part of the trajectory.
          enum:
          - to_pre_grasp
          - approach
          - close
        last_sample:
          type: integer
          format: uint32
          minimum: 0
          maximum: 4294967295
        start_s:
          type: number
          format: double
    Verdict:
      type: object
      required:
      - success
      - reason
      - contacts
      properties:
        closed_width:
          type:
          - number
          - 'null'
          format: double
          description: Pad separation when both pads stopped (m).
        collided_with:
          type:
          - integer
          - 'null'
          format: uint32
          description: 'What a collision hit: 0 the table, k ≥ 1 object k.'
          minimum: 0
          maximum: 4294967295
        contacts:
          type: array
          items:
            $ref: '#/components/schemas/Contact'
          description: Left pad (x = −w/2 side), right pad; empty when the pads touched nothing.
        min_mu:
          type:
          - number
          - 'null'
          format: double
          description: The exact friction coefficient force closure needs.
        object:
          type:
          - integer
          - 'null'
          format: uint32
          description: Label of the object held.
          minimum: 0
          maximum: 4294967295
        quality_mu:
          type:
          - number
          - 'null'
          format: double
          description: Smallest μ of {0.2, 0.4, …, 1.2} at which force closure holds.
        reason:
          type: string
          description: Why the grasp failed, or `ok`.
          enum:
          - ok
          - collision
          - no_contact
          - different_objects
          - no_force_closure
        success:
          type: boolean
      additionalProperties: false
    Workspace:
      type: object
      required:
      - min
      - max
      properties:
        max:
          type: array
          items:
            type: number
            format: double
          maxItems: 3
          minItems: 3
        min:
          type: array
          items:
            type: number
            format: double
          maxItems: 3
          minItems: 3
      additionalProperties: false
  securitySchemes:
    bearer:
      type: http
      scheme: bearer
      description: '`Authorization: Bearer <token>` when graspd runs with --auth-token-file or GRASPD_AUTH_TOKEN'
