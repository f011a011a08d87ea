package org.skillkg.neo4j;

import java.io.IOException;
import java.nio.file.Files;
import java.nio.file.Path;
import java.time.Duration;
import java.util.concurrent.CountDownLatch;
import org.neo4j.configuration.GraphDatabaseInternalSettings;
import org.neo4j.configuration.GraphDatabaseSettings;
import org.neo4j.configuration.connectors.BoltConnector;
import org.neo4j.configuration.connectors.BoltConnectorInternalSettings;
import org.neo4j.configuration.helpers.SocketAddress;
import org.neo4j.dbms.api.DatabaseManagementService;
import org.neo4j.dbms.api.DatabaseManagementServiceBuilder;
import org.neo4j.io.ByteUnit;

/**
 * Starts an embedded Neo4j community DBMS with the Bolt connector on a loopback address.
 *
 * <p>Arguments: {@code --home DIR} (Neo4j home: data/ and logs/ go under it), {@code --port N},
 * optional {@code --host ADDR} (default 127.0.0.1), {@code --user NAME} (default neo4j) and
 * {@code --pagecache MB} (default 128). The password is read from the environment variable
 * {@value #PASSWORD_ENV}, never from the command line, so that it does not show in {@code ps}.
 *
 * <p>Prints {@code READY bolt://HOST:PORT} on stdout once Bolt accepts connections with the
 * given credentials, and shuts the DBMS down cleanly on SIGTERM or SIGINT (a shutdown hook).
 * Exit codes: 0 after a clean shutdown, 2 for bad arguments, 3 when the DBMS cannot start.
 */
public final class Launcher {
    /** Environment variable holding the password of the user. */
    public static final String PASSWORD_ENV = "SKILLKG_NEO4J_LAUNCHER_PASSWORD";

    private Launcher() {}

    public static void main(String[] args) {
        Options options;
        try {
            options = Options.parse(args, System.getenv(PASSWORD_ENV));
        } catch (IllegalArgumentException e) {
            System.err.println("skillkg-neo4j-launcher: " + e.getMessage());
            System.err.println(Options.USAGE);
            System.exit(2);
            return;
        }
        try {
            run(options);
        } catch (Exception e) {
            e.printStackTrace(System.err);
            // Last, so that the end of the log names the reason (the stack is long).
            System.err.println("skillkg-neo4j-launcher: Neo4j failed to start: " + causes(e));
            System.err.flush();
            // halt, not exit: a half-started DBMS may hold non-daemon threads.
            Runtime.getRuntime().halt(3);
        }
    }

    private static void run(Options options) throws IOException, InterruptedException {
        Path home = options.home();
        Files.createDirectories(home);
        Files.createDirectories(home.resolve("import"));
        boolean fresh = InitialPassword.isFreshStore(home);
        if (fresh) {
            InitialPassword.write(home, options.password());
            log("fresh store: initial password of user 'neo4j' set before the first start");
        }

        long started = System.nanoTime();
        DatabaseManagementService dbms =
                new DatabaseManagementServiceBuilder(home)
                        .setConfig(GraphDatabaseSettings.auth_enabled, true)
                        .setConfig(BoltConnector.enabled, true)
                        .setConfig(
                                BoltConnector.listen_address,
                                new SocketAddress(options.host(), options.port()))
                        .setConfig(
                                BoltConnector.advertised_address,
                                new SocketAddress(options.host(), options.port()))
                        .setConfig(
                                BoltConnector.encryption_level,
                                BoltConnector.EncryptionLevel.DISABLED)
                        .setConfig(
                                GraphDatabaseSettings.pagecache_memory,
                                ByteUnit.mebiBytes(options.pagecacheMb()))
                        // Small, non-preallocated transaction logs: a dev/test server.
                        .setConfig(GraphDatabaseSettings.preallocate_logical_logs, false)
                        .setConfig(
                                GraphDatabaseSettings.logical_log_rotation_threshold,
                                ByteUnit.mebiBytes(16))
                        .setConfig(GraphDatabaseSettings.keep_logical_logs, "2 files")
                        .setConfig(GraphDatabaseSettings.udc_enabled, false)
                        // LOAD CSV may not read the server's files (file:/// URLs), in any
                        // session: Neo4j runs LOAD CSV even in a read-only one. Should file
                        // URLs ever be allowed, they resolve inside an empty import folder.
                        .setConfig(GraphDatabaseSettings.allow_file_urls, false)
                        .setConfig(
                                GraphDatabaseSettings.load_csv_file_url_root,
                                home.resolve("import"))
                        .setConfig(
                                GraphDatabaseSettings.transaction_timeout, Duration.ofMinutes(10))
                        // The Bolt server waits 5 s + 5 s for idle Netty loops by default on
                        // shutdown: nothing to wait for on a loopback test server.
                        .setConfig(GraphDatabaseInternalSettings.netty_server_shutdown_quiet_period, 0)
                        .setConfig(
                                BoltConnectorInternalSettings.thread_pool_shutdown_wait_time,
                                Duration.ofSeconds(1))
                        .setConfig(
                                BoltConnectorInternalSettings.connection_shutdown_wait_time,
                                Duration.ofSeconds(1))
                        .build();

        CountDownLatch stopped = new CountDownLatch(1);
        Runtime.getRuntime()
                .addShutdownHook(
                        new Thread(
                                () -> {
                                    log("shutdown requested: stopping Neo4j");
                                    try {
                                        dbms.shutdown();
                                        log("STOPPED");
                                    } finally {
                                        stopped.countDown();
                                    }
                                },
                                "skillkg-neo4j-shutdown"));

        if (fresh) {
            // Read once, when the system database was created; removed so that it is never
            // applied again over a password set later.
            InitialPassword.remove(home);
        }
        Users.ensure(dbms, options.user(), options.password());
        double seconds = (System.nanoTime() - started) / 1e9;
        System.out.printf(
                "READY bolt://%s:%d (Neo4j %s, user %s, started in %.1f s)%n",
                options.host(),
                options.port(),
                org.neo4j.kernel.internal.Version.getNeo4jVersion(),
                options.user(),
                seconds);
        System.out.flush();
        stopped.await();
    }

    /** The messages of {@code e} and its causes, outermost first. */
    private static String causes(Throwable e) {
        StringBuilder text = new StringBuilder(String.valueOf(e));
        for (Throwable cause = e.getCause(); cause != null && cause != e; cause = cause.getCause()) {
            text.append(" <- caused by: ").append(cause);
            if (cause.getCause() == cause) {
                break;
            }
        }
        return text.toString();
    }

    static void log(String message) {
        System.out.println("skillkg-neo4j-launcher: " + message);
        System.out.flush();
    }
}
