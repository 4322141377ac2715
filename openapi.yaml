openapi: 3.1.0
info:
  title: graspd
  description: 'Grasp planning: ranked 6-DoF parallel-jaw grasps for a point cloud. Units: meters, radians, seconds; poses are 16 row-major numbers, quaternions (w, x, y, z).'
  license:
    name: Apache-2.0
  version: 0.1.0
paths:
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
      summary: Prometheus metrics (text exposition format 0.0.4).
      operationId: metrics
      responses:
        '200':
          description: ''
          content:
            text/plain:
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
          description: ''
          content:
            application/yaml:
              schema:
                type: string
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
          description: Too many plans in flight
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
        '404':
          description: Unknown model_id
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
        '503':
          description: Too many requests in flight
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
components:
  schemas:
    Cloud:
      type: object
      description: 'The scene cloud in the camera frame: exactly one of the fields.'
      properties:
        depth:
          oneOf:
          - type: 'null'
          - $ref: '#/components/schemas/Depth'
        pcd_b64:
          type:
          - string
          - 'null'
          description: Base64 of a PCD file (ascii or binary).
        ply_b64:
          type:
          - string
          - 'null'
          description: Base64 of a PLY file (ascii or binary).
        points:
          type:
          - array
          - 'null'
          items:
            type: array
            items:
              type: number
              format: double
        points_b64:
          type:
          - string
          - 'null'
          description: Base64 of little-endian f32 x, y, z, x, y, z, ...
      additionalProperties: false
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
          format: int64
          minimum: 0
        after_voxel:
          type: integer
          format: int64
          minimum: 0
        dropped_non_finite:
          type: integer
          format: int64
          minimum: 0
        input_points:
          type: integer
          format: int64
          minimum: 0
        points_used:
          type: integer
          format: int64
          minimum: 0
        table_inliers:
          type: integer
          format: int64
          minimum: 0
    Depth:
      type: object
      description: A depth image (exactly one of `png_b64`, `f32_b64`) and its pinhole intrinsics in pixels.
      required:
      - width
      - height
      - fx
      - fy
      - cx
      - cy
      - depth_scale
      properties:
        cx:
          type: number
          format: double
        cy:
          type: number
          format: double
        depth_scale:
          type: number
          format: double
          description: Meters per stored unit (0.001 for a PNG in millimeters, 1 for f32 meters).
        f32_b64:
          type:
          - string
          - 'null'
          description: Base64 of little-endian f32 depth values, row-major.
        fx:
          type: number
          format: double
        fy:
          type: number
          format: double
        height:
          type: integer
          format: int32
          minimum: 0
        png_b64:
          type:
          - string
          - 'null'
          description: Base64 of a 16-bit grayscale PNG.
        width:
          type: integer
          format: int32
          minimum: 0
      additionalProperties: false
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
        message:
          type: string
          description: What is wrong, with the numbers.
    Grasp:
      type: object
      required:
      - pose
      - position
      - orientation_wxyz
      - width
      - score
      - base_point
      properties:
        base_point:
          type: array
          items:
            type: number
            format: double
          description: Center of the palm face (the paper's grasp base point).
          maxItems: 3
          minItems: 3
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
        joints:
          type:
          - array
          - 'null'
          items:
            type: number
            format: double
          description: The UR5's joint solution for the grasp (rad); null when no robot check ran.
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
        pose:
          type: array
          items:
            type: number
            format: double
          description: TCP pose in the cloud's frame, 16 row-major numbers (+z approach, +x closing).
          maxItems: 16
          minItems: 16
        position:
          type: array
          items:
            type: number
            format: double
          maxItems: 3
          minItems: 3
        score:
          type: number
          format: double
          description: In [0, 1].
        width:
          type: number
          format: double
          description: Opening between the pads (m).
    Gripper:
      type: object
      description: Overrides of the default gripper geometry (m, kg); omitted fields keep the SPEC default.
      properties:
        finger_depth:
          type:
          - number
          - 'null'
          format: double
        finger_length:
          type:
          - number
          - 'null'
          format: double
        finger_thickness:
          type:
          - number
          - 'null'
          format: double
        finger_tip_z:
          type:
          - number
          - 'null'
          format: double
        mass:
          type:
          - number
          - 'null'
          format: double
        max_width:
          type:
          - number
          - 'null'
          format: double
        palm_thickness:
          type:
          - number
          - 'null'
          format: double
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
          format: int64
          minimum: 0
        votes:
          type: integer
          format: int64
          minimum: 0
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
          format: int64
          description: Learned parameters (0 for the geometric planner).
          minimum: 0
        version:
          type: string
    ModelCloud:
      type: object
      description: An inline model in its own frame; `normals` (outward, one per point) optional.
      required:
      - points
      properties:
        normals:
          type:
          - array
          - 'null'
          items:
            type: array
            items:
              type: number
              format: double
        points:
          type: array
          items:
            type: array
            items:
              type: number
              format: double
      additionalProperties: false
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
          maxItems: 3
          minItems: 3
      additionalProperties: false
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
        cloud:
          $ref: '#/components/schemas/Cloud'
        gripper:
          oneOf:
          - type: 'null'
          - $ref: '#/components/schemas/Gripper'
        max_grasps:
          type:
          - integer
          - 'null'
          format: int32
          description: Default 10.
          minimum: 0
        num_points:
          type:
          - integer
          - 'null'
          format: int32
          description: Points kept by farthest point sampling; default 1024.
          minimum: 0
        obstacles:
          type: array
          items:
            $ref: '#/components/schemas/Obstacle'
        planner:
          type:
          - string
          - 'null'
          description: '`network` (default) or `geometric`.'
        robot:
          oneOf:
          - type: 'null'
          - $ref: '#/components/schemas/Robot'
        seed:
          type:
          - integer
          - 'null'
          format: int64
          description: Default 0.
          minimum: 0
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
        workspace:
          oneOf:
          - type: 'null'
          - $ref: '#/components/schemas/Workspace'
            description: Points outside this box are dropped first.
      additionalProperties: false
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
        candidates:
          type: integer
          format: int64
          description: Candidates generated before filtering.
          minimum: 0
        cloud:
          $ref: '#/components/schemas/CloudStats'
        grasps:
          type: array
          items:
            $ref: '#/components/schemas/Grasp'
          description: Best first.
        model:
          $ref: '#/components/schemas/Model'
        rejected:
          type: object
          description: Rejected candidates by reason (every reason, zeros included).
          additionalProperties:
            type: integer
            format: int64
            minimum: 0
          propertyNames:
            type: string
        table:
          oneOf:
          - type: 'null'
          - $ref: '#/components/schemas/Plane'
            description: The table plane the scene constraints used, if one was found or given.
        timings_ms:
          type: object
          description: Milliseconds per stage, in execution order.
          additionalProperties:
            type: number
            format: double
          propertyNames:
            type: string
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
        normal:
          type: array
          items:
            type: number
            format: double
          maxItems: 3
          minItems: 3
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
          format: int32
          description: K, ICP steps per pass; default 50, at most 1000.
          minimum: 0
        init_pose:
          type:
          - array
          - 'null'
          items:
            type: number
            format: double
          description: T_init, model → scene, 16 row-major numbers.
        matching_epsilon:
          type:
          - number
          - 'null'
          format: double
          description: Matching tolerance coefficient of eq. 2.9; default 0.6.
        model_cloud:
          oneOf:
          - type: 'null'
          - $ref: '#/components/schemas/ModelCloud'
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
          format: int64
          minimum: 0
        table:
          oneOf:
          - type: 'null'
          - $ref: '#/components/schemas/Plane'
            description: The table plane (n·p + d = 0) when known; otherwise estimated, unless `no_table`.
      additionalProperties: false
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
          format: int64
          minimum: 0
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
          format: int64
          description: Scene points left for registration after the table and speckle removal.
          minimum: 0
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
    Robot:
      type: object
      description: The UR5 every returned grasp must be reachable by; omitted fields keep the SPEC default.
      properties:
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
        joint_state:
          type:
          - array
          - 'null'
          items:
            type: number
            format: double
          description: Current joints (rad); default the standby pose (0, −π/2, π/2, −π/2, −π/2, 0).
          maxItems: 6
          minItems: 6
        tcp_offset:
          type:
          - number
          - 'null'
          format: double
          description: Flange-to-TCP distance along the flange z axis (m), in (0, 0.5]; default 0.145.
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
      required:
      - kind
      properties:
        kind:
          type: string
          description: '`pick`, `door_handle`, `kettle_handle`, `drawer_pull` or `custom`.'
      additionalProperties: false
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
